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

// Request text quoted in a message: at most 60 bytes, so a 64 KB field
// name cannot make a 64 KB "one line" (Error turns control bytes into '?').
std::string quoted(const std::string& text) {
  return "'" + (text.size() > 60 ? text.substr(0, 60) + "..." : text) + "'";
}

HttpReply error(int status, const std::string& message) {
  // Through Error, so every reply, not only BadInput's, is one printable line.
  return jsonReply(status, {{"error", Error(ErrorKind::Internal, message).what()}});
}

const char* typeWord(nlohmann::json::value_t t) {
  using V = nlohmann::json::value_t;
  switch (t) {
    case V::boolean: return "a boolean";
    case V::object: return "an object";
    case V::array: return "an array";
    case V::string: return "a string";
    case V::null: return "null";
    case V::number_integer:
    case V::number_unsigned:
    case V::number_float: return "a number";
    default: return "something else";
  }
}

// One field a request body may carry.
struct Field {
  const char* name;
  nlohmann::json::value_t type;
  bool required;
};

// The body of `what` ("POST /api/save") as an object holding exactly
// `fields`, each of its type; anything else is BadInput naming the field, so
// no later get<>() or value() can throw nlohmann's type_error (a 500: found
// with {"overwrite": null} on /api/save). An empty body is {}.
nlohmann::json parseBody(const std::string& what, const std::string& body, const std::vector<Field>& fields,
                         const char* example) {
  nlohmann::json j = nlohmann::json::object();
  if (!body.empty()) {
    try {
      j = nlohmann::json::parse(body);
    } catch (const nlohmann::json::exception& e) {
      // A parse error, or a number too large for a double (out_of_range.406,
      // found by fuzz_preview). nlohmann's text is
      // "[json.exception.parse_error.101] parse error at line 1, ...": keep its sentence.
      std::string text = e.what();
      const size_t at = text.find("] ");
      badInput(what + ": malformed JSON: " + (at == std::string::npos ? text : text.substr(at + 2)));
    }
  }
  if (!j.is_object()) badInput(what + ": the body must be a JSON object such as " + example + ", got " + typeWord(j.type()));
  for (const auto& [key, value] : j.items()) {
    const Field* f = nullptr;
    for (const Field& g : fields)
      if (key == g.name) f = &g;
    if (!f) {
      std::string takes = fields.empty() ? "it takes none: send {}" : "it takes";
      for (size_t i = 0; i < fields.size(); ++i)
        takes += std::string(i ? ", '" : " '") + fields[i].name + "' (" + typeWord(fields[i].type) + ")";
      badInput(what + ": unknown field " + quoted(key) + "; " + takes);
    }
    if (value.type() != f->type)
      badInput(what + ": '" + f->name + "' must be " + typeWord(f->type) + ", got " + typeWord(value.type()));
  }
  for (const Field& f : fields)
    if (f.required && !j.contains(f.name)) badInput(what + ": missing field '" + f.name + "', e.g. " + example);
  return j;
}

// GET requests take no body (a body is an extra field nobody reads).
void noBody(const HttpRequest& r) {
  if (!r.body.empty()) badInput("GET " + r.path + ": takes no body (got " + std::to_string(r.body.size()) + " bytes)");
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
    // The event stream only reads the progress hub: a page that (re)connects
    // mid-render must not wait for the render it wants to follow.
    if (r.path.rfind("/api/", 0) != 0 || r.path == "/api/events") return route(r);
    std::lock_guard<std::mutex> lock(mutex_);
    return route(r);
  } catch (const Error& e) {
    return error(e.kind() == ErrorKind::BadInput ? 400 : 500, e.what());
  } catch (const std::exception& e) {
    return error(500, std::string("internal error: ") + e.what());
  }
}

HttpReply PreviewHandler::route(const HttpRequest& r) {
  using V = nlohmann::json::value_t;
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
  const bool getPath = r.path == "/" || r.path == "/index.html" || r.path == "/app.js" || r.path == "/app.css" ||
                       r.path == "/api/state" || r.path == "/api/view.svg" || r.path == "/api/view-tiled.svg" ||
                       r.path == "/api/marks.bin" ||
                       r.path == "/api/events";
  if (getPath && !get) return error(405, r.path + ": GET only");
  if (getPath) noBody(r);
  if (r.path == "/" || r.path == "/index.html") return asset("index.html", "text/html; charset=utf-8");
  if (r.path == "/app.js") return asset("app.js", "text/javascript; charset=utf-8");
  if (r.path == "/app.css") return asset("app.css", "text/css; charset=utf-8");
  if (r.path == "/api/state") return jsonReply(200, state_.state());
  if (r.path == "/api/view.svg" || r.path == "/api/view-tiled.svg") {
    HttpReply out;
    out.type = "image/svg+xml";
    out.body = r.path == "/api/view.svg" ? state_.svg() : state_.tiledSvg();
    return out;
  }
  if (r.path == "/api/marks.bin") return {200, "application/octet-stream", state_.marksBin()};
  // The stream itself is the transport's (tools/cmd_preview.cpp): a 200 here
  // means "open it".
  if (r.path == "/api/events") return {200, "text/event-stream", ""};
  if (!post && (r.path == "/api/set" || r.path == "/api/save" || r.path == "/api/export"))
    return error(405, r.path + ": POST only");
  if (r.path == "/api/set") {
    const nlohmann::json body = parseBody("POST /api/set", r.body, {{"set", V::object, true}},
                                          R"({"set": {"camera.azimuth": 30}})");
    state_.set(body.at("set"));
    return jsonReply(200, state_.state());
  }
  if (r.path == "/api/save") {
    const nlohmann::json body =
        parseBody("POST /api/save", r.body, {{"overwrite", V::boolean, false}}, R"({"overwrite": true})");
    const bool overwrite = body.contains("overwrite") && body.at("overwrite").get<bool>();
    try {
      return jsonReply(200, {{"path", state_.save(overwrite)}});
    } catch (const Error& e) {
      // Tell "exists" apart so the page can offer to overwrite.
      if (!overwrite && std::string(e.what()).find("exists already") != std::string::npos) return error(409, e.what());
      throw;
    }
  }
  if (r.path == "/api/export") {
    parseBody("POST /api/export", r.body, {}, "{}");
    return jsonReply(200, {{"files", state_.exportOutputs()}});
  }
  return error(404, "no such page: " + quoted(r.path));
}

std::string makePreviewToken() {
  std::random_device rd;
  char b[33];
  for (int i = 0; i < 4; ++i) std::snprintf(b + 8 * i, 9, "%08x", unsigned(rd()));
  return b;
}

}  // namespace vf
