// Progress on stderr: a live line when stderr is a terminal, otherwise one
// summary line per finished step with its time, and for a step running
// longer than 10 s (a location with a tiny step) a "label 40% (20 s)" line
// every 10 s so a log shows it is alive; quiet silences all of it.
#pragma once
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace vf {

class Progress {
 public:
  explicit Progress(bool quiet);
  void setQuiet(bool quiet) { quiet_ = quiet; }
  void begin(const std::string& label);
  void update(double fraction);  // 0..1, throttled
  void end(const std::string& summary);
  // One line on stderr, "volumeflies: warning: TEXT", quiet or not (a
  // warning is about the picture, not the progress), kept for callers that
  // show them elsewhere (tests, the Python module); a line already given is
  // not repeated.
  void warn(const std::string& text);
  const std::vector<std::string>& warnings() const { return warnings_; }
  double lastSeconds() const { return last_; }

  // Also told every begin, update and end, quiet or not (the preview's
  // progress bar): label, fraction 0..1, and at the end the summary.
  struct Report {
    std::string label, summary;
    double fraction = 0.0;
    bool done = false;
  };
  void setListener(std::function<void(const Report&)> listener) { listener_ = std::move(listener); }

 private:
  bool quiet_, tty_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  double last_ = 0.0;
  std::function<void(const Report&)> listener_;
  std::vector<std::string> warnings_;
};

}  // namespace vf
