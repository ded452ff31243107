// The preview's requests, without the sockets (cpp-httplib carries them in
// tools/cmd_preview.cpp): the token check, the routes, body limits and the
// one-line errors, so the handlers are tested without a browser or a port.
//
//   GET  /, /app.js, /app.css     the page, served from the binary
//   GET  /api/state               the scene's parameters, histograms, stats
//   GET  /api/view.svg            the current picture
//   GET  /api/view-tiled.svg      the same, its dots split by place, for
//                                 the page to paint (preview/tiled_svg.h)
//   GET  /api/marks.bin           its marks, for the page's canvas while the
//                                 camera moves (preview/marks_binary.h)
//   POST /api/set {"set": {...}}  change settings, redraw; the new state
//   POST /api/save {"overwrite"}  NAME.tuned.toml beside the scene
//   POST /api/export              the scene's outputs, as `render` writes them
//   GET  /api/events              progress (server-sent events): checked
//                                 here, streamed by tools/cmd_preview.cpp
//
// Every request needs ?token=... ; without it 403. Bad input is 400 with
// {"error": "<the CLI's one-line message>"}: malformed JSON, a body that is
// not an object, an unknown, missing or wrongly typed field (each named),
// a body on a GET. Never a 500 for anything a client can send.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "core/progress.h"
#include "preview/preview.h"

namespace vf {

struct HttpRequest {
  std::string method, path, token, body;
};

struct HttpReply {
  int status = 200;
  std::string type = "application/json", body;
};

// Request bodies past this are refused (413) before they are parsed.
constexpr size_t kMaxPreviewBody = 64 * 1024;

// The progress reports of the runs, for any number of event streams.
class ProgressHub {
 public:
  void publish(const Progress::Report& r);
  // Waits up to `ms` for an event after `seen`; returns its text (a JSON
  // object) and advances `seen`, or "" on a timeout.
  std::string next(uint64_t& seen, int ms);
  uint64_t latest() const;
  void close();
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<uint64_t, std::string>> events_;
  uint64_t count_ = 0;
  bool closed_ = false;
};

class PreviewHandler {
 public:
  PreviewHandler(PreviewState& state, std::string token) : state_(state), token_(std::move(token)) {}
  // Thread-safe: requests that touch the scene run one at a time.
  HttpReply handle(const HttpRequest& r);
  bool authorised(const std::string& token) const;

 private:
  HttpReply route(const HttpRequest& r);
  PreviewState& state_;
  std::string token_;
  std::mutex mutex_;
};

// A fresh 128-bit token, hex.
std::string makePreviewToken();
// The page's files (tools/preview/), embedded by cmake/EmbedFiles.cmake.
struct EmbeddedPageFile {
  const char* file;  // "index.html", "app.js", "app.css"
  const char* source;
};
const std::vector<EmbeddedPageFile>& previewPageFiles();

}  // namespace vf
