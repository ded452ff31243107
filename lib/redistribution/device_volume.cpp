#include "redistribution/device_volume.h"

#include <mutex>

namespace vf {

DeviceVolume deviceVolume(ComputeDevice& dev, const Volume& vol) {
  // One cached upload: a scene works on one volume, and holding more would
  // double device memory for nothing.
  static std::mutex mutex;
  // Never destroyed: releasing OpenCL objects during exit can crash drivers.
  static DeviceBuffer& buffer = *new DeviceBuffer;
  static uint64_t volumeId = 0;
  static ComputeDevice* device = nullptr;
  std::lock_guard<std::mutex> lock(mutex);
  if (volumeId != vol.id() || device != &dev) {
    buffer = DeviceBuffer::copyOf(dev, vol.dense(), CL_MEM_READ_ONLY);
    volumeId = vol.id();
    device = &dev;
  }
  DeviceVolume d{&buffer, {}, {}};
  for (int a = 0; a < 3; ++a) {
    d.dims.s[a] = cl_int(vol.dims()[a]);
    d.indexPerWindow.s[a] = cl_float(1.0 / vol.voxelInWindow()[a]);
  }
  d.dims.s[3] = 0;
  d.indexPerWindow.s[3] = 0;
  return d;
}

}  // namespace vf
