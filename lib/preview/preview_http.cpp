#include "preview/preview_http.h"

#include <chrono>
#include <cstdio>
#include <random>

#include "core/error.h"

namespace vf {

namespace {

HttpReply jsonReply(int status, const nlohmann::json& j) {
  HttpReply r;
  r.status = status;
  // Messages quote what the request sent, which need not be UTF-8 (found by
  // fuzz_preview): such bytes become U+FFFD rather than an exception.
  r.body = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

HttpReply error(int status, const std::string& message) { return jsonReply(status, {{"error", message}}); }

nlohmann::json parseBody(const std::string& body) {
  if (body.empty()) return nlohmann::json::object();
  try {
    nlohmann::json j = nlohmann::json::parse(body);
    if (!j.is_object()) badInput("request: the body must be a JSON object");
    return j;
  } catch (const nlohmann::json::exception& e) {
    // A parse error, or a number too large for a double (out_of_range.406,
    // found by fuzz_preview). nlohmann's text is
    // "[json.exception.parse_error.101] parse error at line 1, ...": keep its sentence.
    std::string what = e.what();
    const size_t at = what.find("] ");
    badInput("request: malformed JSON: " + (at == std::string::npos ? what : what.substr(at + 2)));
  }
}

}  // namespace

void ProgressHub::publish(const Progress::Report& r) {
  nlohmann::json j{{"label", r.label}, {"fraction", r.fraction}, {"done", r.done}};
  if (r.done) j["summary"] = r.summary;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    events_.emplace_back(++count_, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    while (events_.size() > 256) events_.pop_front();
  }
  cv_.notify_all();
}

std::string ProgressHub::next(uint64_t& seen, int ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::milliseconds(ms), [&] { return closed_ || count_ > seen; });
  if (closed_ || count_ <= seen) return "";
  for (const auto& [n, text] : events_)
    if (n > seen) {
      seen = n;
      return text;
    }
  seen = count_;
  return "";
}

uint64_t ProgressHub::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_;
}

void ProgressHub::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool ProgressHub::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_;
}

bool PreviewHandler::authorised(const std::string& token) const {
  // Length first, then every byte: the time taken tells nothing of the prefix.
  if (token.size() != token_.size()) return false;
  unsigned diff = 0;
  for (size_t i = 0; i < token.size(); ++i) diff |= unsigned(token[i] ^ token_[i]);
  return diff == 0;
}

HttpReply PreviewHandler::handle(const HttpRequest& r) {
  if (!authorised(r.token)) return error(403, "this preview needs the token it printed: open the URL it gave");
  if (r.body.size() > kMaxPreviewBody)
    return error(413, "request: the body is over " + std::to_string(kMaxPreviewBody / 1024) + " KB");
  try {
    if (r.path.rfind("/api/", 0) != 0) return route(r);
    std::lock_guard<std::mutex> lock(mutex_);
    return route(r);
  } catch (const Error& e) {
    return error(e.kind() == ErrorKind::BadInput ? 400 : 500, e.what());
  } catch (const std::exception& e) {
    return error(500, std::string("internal error: ") + e.what());
  }
}

HttpReply PreviewHandler::route(const HttpRequest& r) {
  const bool get = r.method == "GET", post = r.method == "POST";
  auto asset = [&](const std::string& name, const char* type) {
    const EmbeddedPageFile* a = nullptr;
    for (const auto& f : previewPageFiles())
      if (name == f.file) a = &f;
    if (!a) return error(500, "the page's " + name + " is missing from this build");
    HttpReply out;
    out.type = type;
    out.body = a->source;
    if (name == "index.html")
      for (size_t at; (at = out.body.find("{{TOKEN}}")) != std::string::npos;) out.body.replace(at, 9, token_);
    return out;
  };
  if (r.path == "/" || r.path == "/index.html") return get ? asset("index.html", "text/html; charset=utf-8") : error(405, "GET only");
  if (r.path == "/app.js") return get ? asset("app.js", "text/javascript; charset=utf-8") : error(405, "GET only");
  if (r.path == "/app.css") return get ? asset("app.css", "text/css; charset=utf-8") : error(405, "GET only");
  if (r.path == "/api/state") return get ? jsonReply(200, state_.state()) : error(405, "GET only");
  if (r.path == "/api/view.svg") {
    if (!get) return error(405, "GET only");
    HttpReply out;
    out.type = "image/svg+xml";
    out.body = state_.svg();
    return out;
  }
  if (!post && (r.path == "/api/set" || r.path == "/api/save" || r.path == "/api/export")) return error(405, "POST only");
  if (r.path == "/api/set") {
    const nlohmann::json body = parseBody(r.body);
    if (!body.contains("set")) badInput("request: expected {\"set\": {\"KEY.PATH\": value, ...}}");
    state_.set(body["set"]);
    return jsonReply(200, state_.state());
  }
  if (r.path == "/api/save") {
    const nlohmann::json body = parseBody(r.body);
    const bool overwrite = body.value("overwrite", false);
    try {
      return jsonReply(200, {{"path", state_.save(overwrite)}});
    } catch (const Error& e) {
      // Tell "exists" apart so the page can offer to overwrite.
      if (!overwrite && std::string(e.what()).find("exists already") != std::string::npos) return error(409, e.what());
      throw;
    }
  }
  if (r.path == "/api/export") {
    parseBody(r.body);
    return jsonReply(200, {{"files", state_.exportOutputs()}});
  }
  return error(404, "no such page: " + r.path);
}

std::string makePreviewToken() {
  std::random_device rd;
  char b[33];
  for (int i = 0; i < 4; ++i) std::snprintf(b + 8 * i, 9, "%08x", unsigned(rd()));
  return b;
}

}  // namespace vf
