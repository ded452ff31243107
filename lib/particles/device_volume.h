// The volume as the kernels see it: the dense normalised values in a device
// buffer plus the scalars that map window positions to voxels. Uploaded once
// per (device, volume), kept on the device (ComputeDevice::resource), and
// reused by every step and behaviour; several volumes may be uploaded at once.
#pragma once
#include "compute/opencl.h"
#include "volume/volume.h"

namespace vf {

struct DeviceVolume {
  const DeviceBuffer* values;
  cl_int4 dims;
  cl_float4 indexPerWindow;
  // Build options of programs that sample it (volume_sampling.cl): "" for
  // the trilinear field, "-DVF_CUBIC=1" for the Catmull–Rom tricubic.
  const char* options = "";
};

// The options above for `vol`'s surface interpolation.
inline const char* samplingOptions(const Volume& vol) {
  return vol.surfaceInterpolation() == SurfaceInterpolation::Cubic ? "-DVF_CUBIC=1" : "";
}

DeviceVolume deviceVolume(ComputeDevice& dev, const Volume& vol);

// Makes buf hold at least `bytes`, reallocating (with room to spare) only to
// grow: per-step buffers then cost no allocation after the first step.
inline void reserveBuffer(DeviceBuffer& buf, ComputeDevice& dev, size_t bytes, cl_mem_flags flags) {
  if (buf.get() && buf.size() >= bytes) return;
  buf = DeviceBuffer(dev, bytes + bytes / 4, flags);
}

}  // namespace vf
