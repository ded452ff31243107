// The one explicit context a run works in, as Embree's objects hang off their
// device: the resource limits, progress reporting, interruption, and every
// shared resource a stage keeps between calls (the compute devices with the
// kernels and uploads built for them, the blur caches, the Embree device).
// A command, a test or a Python caller creates one, passes it down and
// releases it; two sessions in one process share nothing, so two scenes can
// run side by side in two threads.
//
// Stages find their resources with session.resource<T>(): T is defined by
// the stage that uses it (BlurCache in volume/blurred_volume.cpp,
// DeviceSlots in compute/opencl.cpp, ...), so core knows none of them.
#pragma once
#include <atomic>
#include <string>

#include "core/limits.h"
#include "core/progress.h"
#include "core/resource_store.h"

namespace vf {

class Session {
 public:
  // limits: 0 fields take their defaults (half the RAM, 50M flies per
  // swarm). quiet silences the progress lines on stderr.
  explicit Session(const ResourceLimits& limits = {}, bool quiet = true);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const ResourceLimits& limits() const { return limits_; }
  void setLimits(const ResourceLimits& limits) { limits_ = limits.resolved(); }
  Progress& progress() { return progress_; }

  // Asks the run to stop at its next safe point (another thread, a Python
  // caller's KeyboardInterrupt). A Ctrl-C of the process (core/interrupt.h)
  // stops every session.
  void interrupt() { interrupted_ = true; }
  void clearInterrupt() { interrupted_ = false; }
  bool interrupted() const;
  // Throws Error(Interrupted) naming `during` when interrupted().
  void throwIfInterrupted(const char* during) const;

  template <class T>
  T& resource() { return resources_.get<T>(); }
  size_t resourceCount() const { return resources_.size(); }

  // Destroys every resource now, newest first (the destructor does it too);
  // the session stays usable and makes them again on demand.
  void release() { resources_.clear(); }

 private:
  ResourceLimits limits_;
  Progress progress_;
  std::atomic<bool> interrupted_{false};
  ResourceStore resources_;
};

}  // namespace vf
