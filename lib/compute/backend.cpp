// The backend rule: where per-particle kernels run, and the session's
// devices, opened once per spec and kept with their built programs.
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include "compute/opencl.h"
#include "core/error.h"
#include "core/session.h"
#include "core/text.h"

namespace vf {

Backend parseBackend(const std::string& value) {
  std::string v = lower(trim(value));
  if (v == "auto") return Backend::Auto;
  if (v == "opencl") return Backend::OpenCL;
  if (v == "reference") return Backend::Reference;
  badInput("unknown backend \"" + value + "\" (valid: auto, opencl, reference)");
}

const char* backendName(Backend b) {
  switch (b) {
    case Backend::Auto: return "auto";
    case Backend::OpenCL: return "opencl";
    case Backend::Reference: return "reference";
  }
  return "?";
}

namespace {
// The devices a session opened, by effective spec, and whether it has said
// that it fell back to the reference path.
struct DeviceSlots {
  struct Slot {
    std::unique_ptr<ComputeDevice> device;
    std::string whyNot;
  };
  std::mutex mutex;
  std::map<std::string, Slot> slots;
  bool noted = false;
};
}  // namespace

ComputeDevice* acquireDevice(Session& session, Backend b, const std::string& spec) {
  if (b == Backend::Reference) return nullptr;
  bool fromEnv = false;
  std::string want = effectiveDeviceSpec(spec, &fromEnv);
  DeviceSlots& d = session.resource<DeviceSlots>();
  std::lock_guard<std::mutex> lock(d.mutex);
  auto it = d.slots.find(want);
  if (it == d.slots.end()) {
    DeviceSlots::Slot slot;
    slot.device = ComputeDevice::open(spec, &slot.whyNot);
    it = d.slots.emplace(want, std::move(slot)).first;
  }
  if (it->second.device) return it->second.device.get();
  // A named device is an explicit request: a typo must not silently fall back.
  if (b == Backend::OpenCL || want != "auto")
    badInput("cannot use OpenCL: " + it->second.whyNot);
  if (!d.noted) {
    d.noted = true;
    std::fprintf(stderr,
                 "volumeflies: note: no OpenCL device (%s); using the slower C++ reference path\n",
                 it->second.whyNot.c_str());
  }
  return nullptr;
}

}  // namespace vf
