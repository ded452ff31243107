// volumeflies preview SCENE.toml: a local web page to tune a scene by eye
// (issue 23 §2). The scene's state and its request handlers are in
// lib/preview/; this file carries them over HTTP with cpp-httplib (Debian's
// libcpp-httplib-dev) and streams the progress reports as server-sent events.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "commands.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "preview/preview_http.h"

#ifdef VF_HAVE_HTTPLIB
#include <httplib.h>
#endif

namespace vf::cli {

namespace {

struct PreviewArgs : RenderArgs {
  std::string host = "127.0.0.1";
  int port = 0;
  int resolution = 0;
};

bool loopback(const std::string& host) { return host == "127.0.0.1" || host == "localhost" || host == "::1"; }

#ifdef VF_HAVE_HTTPLIB
void runPreview(const PreviewArgs& a, const Common& common) {
  Session& session = common.session;
  session.progress().setQuiet(common.quiet);
  PreviewOptions opt;
  opt.run = toRunOptions(a);
  opt.run.outDir.clear();  // outputs go where the scene says, inside its folder
  opt.resolution = a.resolution;
  ProgressHub hub;
  session.progress().setListener([&hub](const Progress::Report& r) { hub.publish(r); });
  // The hub dies with this call, whichever way it ends.
  struct Unhook {
    Progress& progress;
    ~Unhook() { progress.setListener(nullptr); }
  } unhook{session.progress()};
  // The port first: a busy one is refused before the scripts run.
  httplib::Server server;
  server.set_payload_max_length(kMaxPreviewBody + 1);
  const int port = a.port > 0 ? (server.bind_to_port(a.host, a.port) ? a.port : -1) : server.bind_to_any_port(a.host);
  if (port <= 0)
    badInput("preview: cannot listen on " + a.host + ":" + std::to_string(a.port) +
             " (in use, or not an address of this machine)");
  PreviewState state(session, a.scene, opt);
  const std::string token = makePreviewToken();
  PreviewHandler handler(state, token);

  auto tokenOf = [](const httplib::Request& req) {
    return req.has_param("token") ? req.get_param_value("token") : req.get_header_value("X-Token");
  };
  auto serve = [&](const httplib::Request& req, httplib::Response& res) {
    // The handler checks every request, the event stream's too; only the
    // stream's body is made here.
    const HttpReply r = handler.handle({req.method, req.path, tokenOf(req), req.body});
    res.status = r.status;
    res.set_header("Cache-Control", "no-store");
    if (req.path == "/api/events" && r.status == 200) {
      auto seen = std::make_shared<uint64_t>(hub.latest());
      res.set_chunked_content_provider("text/event-stream", [&hub, seen](size_t, httplib::DataSink& sink) {
        // One event or a keep-alive comment per call; a client that went
        // away ends the stream, the server goes on.
        const std::string e = hub.next(*seen, 15000);
        if (hub.closed()) {
          sink.done();
          return true;
        }
        const std::string text = e.empty() ? std::string(": alive\n\n") : "event: progress\ndata: " + e + "\n\n";
        return sink.write(text.data(), text.size());
      });
      return;
    }
    // Sent as a sized content provider, which cpp-httplib never compresses:
    // with a browser's "Accept-Encoding: br" it brotli-compresses a body at
    // its slowest quality, 1.5 s for the demo's 0.8 MB SVG against 9 ms to
    // send it as it is over loopback.
    auto body = std::make_shared<std::string>(r.body);
    if (body->empty()) {
      res.set_content("", r.type);
      return;
    }
    res.set_content_provider(body->size(), r.type, [body](size_t offset, size_t length, httplib::DataSink& sink) {
      return sink.write(body->data() + offset, length);
    });
  };
  // Every method reaches the handler, so a PUT is its 405, not httplib's 404.
  server.Get(R"(/.*)", serve);
  server.Post(R"(/.*)", serve);
  server.Put(R"(/.*)", serve);
  server.Patch(R"(/.*)", serve);
  server.Delete(R"(/.*)", serve);
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.status == 413)
      res.set_content(R"({"error":"request: the body is too large"})", "application/json");
  });
  if (!loopback(a.host))
    std::fprintf(stderr, "preview: warning: listening on %s, not only this machine: anyone who can reach it and has the "
                         "token can change the scene and write files in its folder\n", a.host.c_str());
  const std::string shown = a.host.find(':') != std::string::npos ? "[" + a.host + "]" : a.host;
  std::printf("preview: http://%s:%d/?token=%s\n", shown.c_str(), port, token.c_str());
  std::fflush(stdout);
  // Ctrl-C (core/interrupt.h) ends the server between requests.
  std::atomic<bool> over{false};
  std::thread watch([&] {
    while (!session.interrupted() && !over) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    hub.close();
    server.stop();
  });
  server.listen_after_bind();
  over = true;
  hub.close();
  watch.join();
  session.throwIfInterrupted("the preview");
}
#else
void runPreview(const PreviewArgs&, const Common&) {
  badInput("preview: this build has no HTTP server; install Debian's libcpp-httplib-dev and build again");
}
#endif

}  // namespace

void addPreview(CLI::App& app, Common& common) {
  auto a = std::make_shared<PreviewArgs>();
  auto* c = app.add_subcommand("preview", "tune a scene by eye in a local web page: orbit, zoom, light, every "
                                          "visualiser and script parameter; save the tuned scene, export its outputs");
  c->add_option("SCENE", a->scene, "scene file (.toml)")->required();
  c->add_option("--host", a->host, "address to listen on (default 127.0.0.1: this machine only)")->capture_default_str();
  c->add_option("--port", a->port, "port (default: a free one)")->check(CLI::Range(0, 65535));
  c->add_option("--resolution", a->resolution,
                "ID-buffer side for the preview's pictures (default: the scene's own; Export always uses the scene's)")
      ->check(CLI::Range(0, 16384));
  addComputeOptions(c, *a, common.session);
  c->callback([a, &common] { runPreview(*a, common); });
}

}  // namespace vf::cli
