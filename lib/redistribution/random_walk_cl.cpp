// randomStepOpenCL: draws the same random numbers as the reference on the
// host (cheap, and keeps one definition of the streams) and runs
// kernels/random_walk.cl for the moves and reprojections.
#include "redistribution/device_volume.h"
#include "redistribution/random_walk.h"

namespace vf {

double randomStepOpenCL(ComputeDevice& dev, const RandomWalkSettings& s, const Volume& vol,
                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal) {
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  if (n == 0) return 0.0;
  DeviceVolume dv = deviceVolume(dev, vol);
  std::vector<cl_float4> p4(n), n4(n);
  std::vector<cl_float2> draws(n);
  for (size_t i = 0; i < n; ++i) {
    p4[i] = {{pos[i][0], pos[i][1], pos[i][2], 0.0f}};
    n4[i] = {{normal[i][0], normal[i][1], normal[i][2], 0.0f}};
    double angle, fraction;
    randomWalkDraw(s, i, angle, fraction);
    draws[i] = {{cl_float(angle), cl_float(fraction)}};
  }
  auto inPos = DeviceBuffer::copyOf(dev, p4, CL_MEM_READ_ONLY);
  auto inNormal = DeviceBuffer::copyOf(dev, n4, CL_MEM_READ_ONLY);
  auto inDraws = DeviceBuffer::copyOf(dev, draws, CL_MEM_READ_ONLY);
  DeviceBuffer outPos(dev, n * sizeof(cl_float4)), outNormal(dev, n * sizeof(cl_float4)), outMotion(dev, n * sizeof(float));
  cl_kernel k = dev.kernel("volume_sampling.cl+random_walk.cl", "random_walk_step");
  setKernelArgs(k, inPos, inNormal, inDraws, *dv.values, dv.dims, dv.indexPerWindow, cl_float(s.maxStep),
                cl_float(s.iso), cl_float(s.damping), cl_int(s.reprojections), outPos, outNormal, outMotion,
                cl_uint(n));
  dev.run(k, n);
  std::vector<float> motion(n);
  outPos.read(p4);
  outNormal.read(n4);
  outMotion.read(motion);
  double total = 0.0;
  for (size_t i = 0; i < n; ++i) {
    newPos[i] = Vec3f(p4[i].s[0], p4[i].s[1], p4[i].s[2]);
    newNormal[i] = Vec3f(n4[i].s[0], n4[i].s[1], n4[i].s[2]);
    total += motion[i];
  }
  return total / double(n);
}

}  // namespace vf
