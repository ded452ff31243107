#include "core/interrupt.h"

#include <csignal>
#include <string>

#include "core/error.h"

namespace vf {

namespace {
volatile std::sig_atomic_t flag = 0;

extern "C" void onSignal(int sig) {
  flag = 1;
  // A second Ctrl-C must not wait for the next safe point.
  std::signal(sig, SIG_DFL);
}
}  // namespace

void installInterruptHandler() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

bool signalled() { return flag != 0; }

void setSignalled(bool on) { flag = on ? 1 : 0; }

void throwIfSignalled(const char* during) {
  if (flag) throw Error(ErrorKind::Interrupted, std::string("interrupted during ") + during);
}

}  // namespace vf
