// libFuzzer target: the preview's request handler (preview/preview_http.h),
// which parses JSON bodies from the page. The first input byte picks the
// request, the rest is its body (seeds: fuzz/make_seeds.py; regressions:
// fuzz/regressions/preview/):
//   0-4, 15  POST /api/set            8  POST /api/save      9  POST /api/export
//   5  GET /api/state   6  GET /api/view.svg   10  GET /api/events (then the
//   events the runs published)   11  GET /api/state with the body
//   7  PUT /api/set   12  GET of the path in the body   13  POST /api/events
//   14  POST /api/set without the token
// The contract: every reply is one the handler documents (200; 400 with a
// one-line message; 403, 404, 405, 409, 413), never a 500 (an internal error
// or an escaped exception), a crash or a sanitizer report; the picture is
// still there after every refusal; and Save and Export write only inside the
// scene's folder, a fresh temporary one (fuzz_support.h's fuzzDir()).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_support.h"
#include "preview/preview_http.h"

namespace {

const char* kScene = R"(seed = 1
[volume]
phantom = "sphere"
size = 24
[output]
files = ["s.svg"]
width_mm = 30
height_mm = 30
dpi = 36
[[swarm]]
name = "ball"
filter = true
[[swarm.script]]
type = "InitIsoBruteforce"
iso = 127.5
step = 0.06
[[swarm.script]]
type = "DistributeFloaters"
steps = 1
[swarm.visualiser]
type = "StippleScaled"
)";

struct Target {
  vf::Session session;
  vf::ProgressHub hub;
  std::string dir;
  std::unique_ptr<vf::PreviewState> state;
  std::unique_ptr<vf::PreviewHandler> handler;
  Target() : dir(vf::fuzz::fuzzDir() + "/preview") {
    std::filesystem::create_directories(dir);
    vf::fuzz::writeFile(dir + "/s.toml", kScene, std::strlen(kScene));
    session.progress().setQuiet(true);
    session.progress().setListener([this](const vf::Progress::Report& r) { hub.publish(r); });
    vf::PreviewOptions opt;
    opt.run.threads = 1;
    opt.run.backend = vf::Backend::Reference;  // no OpenCL device per process
    state = std::make_unique<vf::PreviewState>(session, dir + "/s.toml", opt);
    handler = std::make_unique<vf::PreviewHandler>(*state, "t");
  }
};

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "preview: %s: %s\n", what, detail.c_str());
  std::abort();
}

// A path the handler says it wrote must be inside the scene's folder.
void expectInside(const std::string& dir, const nlohmann::json& path) {
  namespace fs = std::filesystem;
  if (!path.is_string()) finding("a written path that is not a string", path.dump());
  const fs::path p = fs::weakly_canonical(path.get<std::string>()), d = fs::weakly_canonical(dir);
  const auto [end, at] = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
  if (end != d.end()) finding("wrote outside the scene's folder", p.string());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Target* target = new Target();
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  const uint8_t pick = data[0] % 16;
  vf::HttpRequest r{"POST", "/api/set", "t", body};
  if (pick == 5) r = {"GET", "/api/state", "t", ""};
  if (pick == 6) r = {"GET", "/api/view.svg", "t", ""};
  if (pick == 7) r = {"PUT", "/api/set", "t", body};
  if (pick == 8) r = {"POST", "/api/save", "t", body};
  if (pick == 9) r = {"POST", "/api/export", "t", body};
  if (pick == 10) r = {"GET", "/api/events", "t", ""};
  if (pick == 11) r = {"GET", "/api/state", "t", body};
  if (pick == 12) r = {"GET", body, "t", ""};
  if (pick == 13) r = {"POST", "/api/events", "t", body};
  if (pick == 14) r = {"POST", "/api/set", "", body};
  const vf::HttpReply reply = target->handler->handle(r);
  const bool known = reply.status == 200 || reply.status == 400 || reply.status == 403 || reply.status == 404 ||
                     reply.status == 405 || reply.status == 409 || reply.status == 413;
  if (!known) finding(("status " + std::to_string(reply.status)).c_str(), reply.body);
  if (reply.status != 200) {
    const nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
    const std::string msg = j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>() : "";
    if (msg.empty() || msg.find('\n') != std::string::npos || reply.body.find('\n') != std::string::npos)
      finding("a refusal without a one-line message", reply.body);
  }
  if (reply.status == 200 && (pick == 8 || pick == 9)) {
    const nlohmann::json j = nlohmann::json::parse(reply.body);
    if (pick == 8) expectInside(target->dir, j.at("path"));
    if (pick == 9)
      for (const auto& f : j.at("files")) expectInside(target->dir, f);
  }
  if (reply.status == 200 && pick == 10) {
    // What the stream would carry: each event one JSON object.
    uint64_t seen = 0;
    for (std::string e; !(e = target->hub.next(seen, 0)).empty();) {
      const nlohmann::json j = nlohmann::json::parse(e, nullptr, false);
      if (!j.is_object() || !j.contains("label") || e.find('\n') != std::string::npos) finding("a bad progress event", e);
    }
  }
  if (target->state->svg().find("<svg") == std::string::npos) finding("the picture is gone after", body);
  return 0;
}
