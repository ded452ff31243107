// Progress on stderr: a live line when stderr is a terminal, otherwise one
// summary line per finished step with its time, and for a step running
// longer than 10 s (a location with a tiny step) a "label 40% (20 s)" line
// every 10 s so a log shows it is alive; quiet silences all of it.
#pragma once
#include <chrono>
#include <string>

namespace vf {

class Progress {
 public:
  explicit Progress(bool quiet);
  void setQuiet(bool quiet) { quiet_ = quiet; }
  void begin(const std::string& label);
  void update(double fraction);  // 0..1, throttled
  void end(const std::string& summary);
  double lastSeconds() const { return last_; }

 private:
  bool quiet_, tty_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  double last_ = 0.0;
};

}  // namespace vf
