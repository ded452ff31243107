// floatersStepOpenCL: uploads the neighbour grid as built on the host and
// runs kernels/redistribute.cl, one work-item per fly in cell order.
#include <numeric>

#include "redistribution/device_volume.h"
#include "redistribution/floaters.h"

namespace vf {

FloaterStepResult floatersStepOpenCL(ComputeDevice& dev, const FloaterSettings& s, const Volume& vol,
                                     const CellGrid& grid, const std::vector<Vec3f>& pos,
                                     const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                                     std::vector<Vec3f>& newNormal) {
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  FloaterStepResult r;
  if (n == 0) return r;
  DeviceVolume dv = deviceVolume(dev, vol);
  auto sortedPos = DeviceBuffer::copyOf(dev, grid.sortedPosition(), CL_MEM_READ_ONLY);
  auto sortedIndex = DeviceBuffer::copyOf(dev, grid.sortedIndex(), CL_MEM_READ_ONLY);
  auto cellStart = DeviceBuffer::copyOf(dev, grid.cellStart(), CL_MEM_READ_ONLY);
  std::vector<cl_float4> n4(n);
  for (size_t i = 0; i < n; ++i) n4[i] = {{normal[i][0], normal[i][1], normal[i][2], 0.0f}};
  auto inNormal = DeviceBuffer::copyOf(dev, n4, CL_MEM_READ_ONLY);
  DeviceBuffer outPos(dev, n * sizeof(cl_float4)), outNormal(dev, n * sizeof(cl_float4));
  DeviceBuffer outEnergy(dev, n * sizeof(float)), outMotion(dev, n * sizeof(float));
  const cl_int4 gdims{{grid.dims()[0], grid.dims()[1], grid.dims()[2], 0}};
  const cl_float4 gorigin{{grid.origin()[0], grid.origin()[1], grid.origin()[2], 0.0f}};
  cl_kernel k = dev.kernel("volume_sampling.cl+redistribute.cl", "floaters_step");
  setKernelArgs(k, sortedPos, sortedIndex, cellStart, inNormal, cl_int(s.sameSideOnly ? 1 : 0), gdims, gorigin, cl_float(grid.cell()), *dv.values, dv.dims,
                dv.indexPerWindow, cl_float(s.sigma), cl_float(s.rate), cl_float(s.maxStep), cl_float(s.stiffnessFloor), cl_float(s.iso),
                cl_float(s.damping), cl_int(s.reprojections), outPos, outNormal, outEnergy, outMotion, cl_uint(n));
  dev.run(k, n);
  std::vector<cl_float4> p4(n);
  std::vector<float> energy(n), motion(n);
  outPos.read(p4);
  outNormal.read(n4);
  outEnergy.read(energy);
  outMotion.read(motion);
  for (size_t i = 0; i < n; ++i) {
    newPos[i] = Vec3f(p4[i].s[0], p4[i].s[1], p4[i].s[2]);
    newNormal[i] = Vec3f(n4[i].s[0], n4[i].s[1], n4[i].s[2]);
  }
  // Host-side sums in fly order: the same total for any device.
  for (size_t i = 0; i < n; ++i) { r.energy += energy[i]; r.meanMotion += motion[i]; }
  r.energy *= 0.5;
  r.meanMotion /= double(n);
  return r;
}

}  // namespace vf
