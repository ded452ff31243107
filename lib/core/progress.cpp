#include "core/progress.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace vf {

Progress::Progress(bool quiet) : quiet_(quiet), tty_(::isatty(2) != 0) {}

void Progress::begin(const std::string& label) {
  label_ = label;
  start_ = lastDraw_ = std::chrono::steady_clock::now();
  if (listener_) listener_({label_, "", 0.0, false});
  if (!quiet_ && tty_) std::fprintf(stderr, "\r\033[K%s ...", label_.c_str());
}

void Progress::update(double fraction) {
  if (listener_) listener_({label_, "", fraction, false});
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  if (!tty_) {
    if (now - lastDraw_ < std::chrono::seconds(10)) return;
    lastDraw_ = now;
    std::fprintf(stderr, "%s %3.0f%% (%.0f s)\n", label_.c_str(), 100.0 * fraction,
                 std::chrono::duration<double>(now - start_).count());
    return;
  }
  if (now - lastDraw_ < std::chrono::milliseconds(200)) return;
  lastDraw_ = now;
  std::fprintf(stderr, "\r\033[K%s %3.0f%%", label_.c_str(), 100.0 * fraction);
}

void Progress::end(const std::string& summary) {
  last_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (listener_) listener_({label_, summary, 1.0, true});
  if (quiet_) return;
  if (tty_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s: %s (%.2f s)\n", label_.c_str(), summary.c_str(), last_);
}

void Progress::warn(const std::string& text) {
  // The same line again (a preview redrawing, a turntable's frames) says
  // nothing new.
  if (std::find(warnings_.begin(), warnings_.end(), text) != warnings_.end()) return;
  warnings_.push_back(text);
  if (tty_ && !quiet_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "volumeflies: warning: %s\n", text.c_str());
}

}  // namespace vf
