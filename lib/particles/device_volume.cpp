#include "particles/device_volume.h"

#include <map>
#include <memory>
#include <mutex>

namespace vf {

namespace {
// The volumes uploaded to one device, by volume (held weakly, so an upload
// goes at the next call once its volume has gone). Several at once: a scene
// may sample more than one volume, and each keeps its upload for every step.
struct DeviceVolumes {
  std::mutex mutex;
  std::map<std::weak_ptr<const void>, DeviceBuffer, std::owner_less<std::weak_ptr<const void>>> uploads;
};
}  // namespace

DeviceVolume deviceVolume(ComputeDevice& dev, const Volume& vol) {
  DeviceVolumes& dv = dev.resource<DeviceVolumes>();
  std::lock_guard<std::mutex> lock(dv.mutex);
  for (auto it = dv.uploads.begin(); it != dv.uploads.end();)
    it = it->first.expired() ? dv.uploads.erase(it) : std::next(it);
  const std::weak_ptr<const void> key(vol.gridHandle());
  auto it = dv.uploads.find(key);
  if (it == dv.uploads.end())
    it = dv.uploads.emplace(key, DeviceBuffer::copyOf(dev, vol.dense(), CL_MEM_READ_ONLY)).first;
  DeviceVolume d{&it->second, {}, {}, samplingOptions(vol)};
  for (int a = 0; a < 3; ++a) {
    d.dims.s[a] = cl_int(vol.dims()[a]);
    d.indexPerWindow.s[a] = cl_float(1.0 / vol.voxelInWindow()[a]);
  }
  d.dims.s[3] = 0;
  d.indexPerWindow.s[3] = 0;
  return d;
}

}  // namespace vf
