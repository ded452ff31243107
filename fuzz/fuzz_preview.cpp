// libFuzzer target: the preview's request handler (preview/preview_http.h),
// which parses JSON bodies from the page. The first input byte picks the
// request (mostly POST /api/set, sometimes a GET or another method), the
// rest is its body. The contract: every reply is one the handler documents
// (200; 400 with a one-line message; 403, 404, 405, 409, 413), never a 500
// (an internal error or an escaped exception), a crash or a sanitizer
// report, and the picture is still there after every refusal.
#include <cstring>
#include <filesystem>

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
  std::unique_ptr<vf::PreviewState> state;
  std::unique_ptr<vf::PreviewHandler> handler;
  Target() {
    const std::string dir = vf::fuzz::fuzzDir() + "/preview";
    std::filesystem::create_directories(dir);
    vf::fuzz::writeFile(dir + "/s.toml", kScene, std::strlen(kScene));
    vf::PreviewOptions opt;
    opt.run.threads = 1;
    opt.run.backend = vf::Backend::Reference;  // no OpenCL device per process
    state = std::make_unique<vf::PreviewState>(session, dir + "/s.toml", opt);
    handler = std::make_unique<vf::PreviewHandler>(*state, "t");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Target* target = new Target();
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  const uint8_t pick = data[0] % 8;
  vf::HttpRequest r{"POST", "/api/set", "t", body};
  if (pick == 5) r = {"GET", "/api/state", "t", ""};
  if (pick == 6) r = {"GET", "/api/view.svg", "t", ""};
  if (pick == 7) r = {"PUT", "/api/set", "t", body};
  const vf::HttpReply reply = target->handler->handle(r);
  const bool known = reply.status == 200 || reply.status == 400 || reply.status == 403 || reply.status == 404 ||
                     reply.status == 405 || reply.status == 409 || reply.status == 413;
  if (!known) {
    std::fprintf(stderr, "preview: status %d: %s\n", reply.status, reply.body.c_str());
    std::abort();
  }
  if (reply.status == 400) {
    const std::string msg = nlohmann::json::parse(reply.body).value("error", std::string());
    if (msg.empty() || msg.find('\n') != std::string::npos) {
      std::fprintf(stderr, "preview: a 400 without a one-line message: %s\n", reply.body.c_str());
      std::abort();
    }
  }
  if (target->state->svg().find("<svg") == std::string::npos) {
    std::fprintf(stderr, "preview: the picture is gone after %s\n", body.c_str());
    std::abort();
  }
  return 0;
}
