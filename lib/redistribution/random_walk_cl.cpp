// randomStepOpenCL: runs kernels/random_walk.cl, which draws the same
// counter-based numbers as the reference. Buffers persist between steps.
#include <mutex>

#include "redistribution/device_volume.h"
#include "redistribution/random_walk.h"

namespace vf {

namespace {
struct Workspace {
  DeviceBuffer pos, normal, outPos, outNormal, outMotion;
  std::vector<cl_float4> hostPos, hostNormal;
  std::vector<float> motion;
  ComputeDevice* device = nullptr;
};


void pack(const std::vector<Vec3f>& v, std::vector<cl_float4>& out) {
  out.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = {{v[i][0], v[i][1], v[i][2], 0.0f}};
}
}  // namespace

double randomStepOpenCL(ComputeDevice& dev, const RandomWalkSettings& s, const Volume& vol,
                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal) {
  static std::mutex mutex;
  // Never destroyed: releasing OpenCL objects during exit can crash drivers.
  static Workspace& ws = *new Workspace;
  std::lock_guard<std::mutex> lock(mutex);
  if (ws.device != &dev) ws = Workspace{}, ws.device = &dev;
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  if (n == 0) return 0.0;
  DeviceVolume dv = deviceVolume(dev, vol);
  pack(pos, ws.hostPos);
  pack(normal, ws.hostNormal);
  const size_t bytes4 = n * sizeof(cl_float4);
  reserveBuffer(ws.pos, dev, bytes4, CL_MEM_READ_ONLY);
  reserveBuffer(ws.normal, dev, bytes4, CL_MEM_READ_ONLY);
  reserveBuffer(ws.outPos, dev, bytes4, CL_MEM_WRITE_ONLY);
  reserveBuffer(ws.outNormal, dev, bytes4, CL_MEM_WRITE_ONLY);
  reserveBuffer(ws.outMotion, dev, n * sizeof(float), CL_MEM_WRITE_ONLY);
  ws.pos.write(ws.hostPos);
  ws.normal.write(ws.hostNormal);
  cl_kernel k = dev.kernel("volume_sampling.cl+random.cl+random_walk.cl", "random_walk_step");
  setKernelArgs(k, ws.pos, ws.normal, cl_ulong(s.seed), cl_ulong(s.stream), *dv.values, dv.dims, dv.indexPerWindow,
                cl_float(s.maxStep), cl_float(s.iso), cl_float(s.damping), cl_int(s.reprojections), ws.outPos,
                ws.outNormal, ws.outMotion, cl_uint(n));
  dev.run(k, n);
  ws.motion.resize(n);
  ws.outPos.read(ws.hostPos);
  ws.outNormal.read(ws.hostNormal);
  ws.outMotion.read(ws.motion);
  double total = 0.0;
  for (size_t i = 0; i < n; ++i) {
    newPos[i] = Vec3f(ws.hostPos[i].s[0], ws.hostPos[i].s[1], ws.hostPos[i].s[2]);
    newNormal[i] = Vec3f(ws.hostNormal[i].s[0], ws.hostNormal[i].s[1], ws.hostNormal[i].s[2]);
    total += ws.motion[i];
  }
  return total / double(n);
}

}  // namespace vf
