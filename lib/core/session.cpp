#include "core/session.h"

#include "core/error.h"
#include "core/interrupt.h"

namespace vf {

Session::Session(const ResourceLimits& limits, bool quiet) : limits_(limits.resolved()), progress_(quiet) {}

Session::~Session() { release(); }

bool Session::interrupted() const { return interrupted_ || signalled(); }

void Session::throwIfInterrupted(const char* during) const {
  if (interrupted()) throw Error(ErrorKind::Interrupted, std::string("interrupted during ") + during);
}

}  // namespace vf
