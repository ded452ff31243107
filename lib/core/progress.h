// Progress on stderr: a live line when stderr is a terminal, otherwise one
// summary line per finished step with its time; quiet silences both.
#pragma once
#include <chrono>
#include <string>

namespace vf {

class Progress {
 public:
  explicit Progress(bool quiet);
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
