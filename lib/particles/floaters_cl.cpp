// floatersStepOpenCL: uploads the neighbour grid as built on the host and
// runs kernels/redistribute.cl, one work-item per fly in cell order. Device
// buffers and host staging persist between steps (they only grow), since
// allocating ~50 MB per step costs more than the copies themselves.
#include <mutex>

#include "particles/device_volume.h"
#include "particles/floaters.h"
#include "particles/pair_energy.h"

namespace vf {

namespace {

// Eight padding entries far away let the kernel read candidates eight at a
// time past the end of the last row.
constexpr size_t kPad = 8;

struct Workspace {
  DeviceBuffer soa[7], sortedIndex, blockStart,
               outPos, outNormal, outEnergy, outMotion, gain, prevEnergy;
  std::vector<float> hostSoa[7];
  std::vector<cl_float4> hostPos, hostOutNormal;
  std::vector<float> energy, motion;
  // Steps on one device share these buffers and the kernel handle.
  std::mutex mutex;
};


template <class T>
void upload(DeviceBuffer& buf, ComputeDevice& dev, const std::vector<T>& v) {
  reserveBuffer(buf, dev, v.size() * sizeof(T), CL_MEM_READ_ONLY);
  buf.write(v);
}

}  // namespace

FloaterStepResult floatersStepOpenCL(ComputeDevice& dev, const FloaterSettings& s, const Volume& vol,
                                     const CellGrid& grid, const std::vector<Vec3f>& pos,
                                     const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                                     std::vector<Vec3f>& newNormal, FloaterAdaptive* adaptive) {
  Workspace& ws = dev.resource<Workspace>();
  std::lock_guard<std::mutex> lock(ws.mutex);
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  FloaterStepResult r;
  if (n == 0) return r;
  DeviceVolume dv = deviceVolume(dev, vol);
  // Structure of arrays in sorted order: x, y, z, x cell, normal x, y, z.
  const auto& sorted = grid.sortedPosition();
  const auto& order = grid.sortedIndex();
  for (auto& a : ws.hostSoa) a.assign(n + kPad, 1e30f);
  for (size_t t = 0; t < n; ++t) {
    for (int c = 0; c < 4; ++c) ws.hostSoa[c][t] = sorted[t][c];
    const Vec3f& nn = normal[order[t]];
    for (int c = 0; c < 3; ++c) ws.hostSoa[4 + c][t] = nn[c];
  }
  for (int c = 0; c < 7; ++c) upload(ws.soa[c], dev, ws.hostSoa[c]);
  upload(ws.sortedIndex, dev, order);
  upload(ws.blockStart, dev, grid.blockStart());
  reserveBuffer(ws.outPos, dev, n * sizeof(cl_float4), CL_MEM_WRITE_ONLY);
  reserveBuffer(ws.outNormal, dev, n * sizeof(cl_float4), CL_MEM_WRITE_ONLY);
  reserveBuffer(ws.outEnergy, dev, n * sizeof(float), CL_MEM_WRITE_ONLY);
  reserveBuffer(ws.outMotion, dev, n * sizeof(float), CL_MEM_WRITE_ONLY);

  if (adaptive) {
    reserveBuffer(ws.gain, dev, n * sizeof(float), CL_MEM_READ_WRITE);
    reserveBuffer(ws.prevEnergy, dev, n * sizeof(float), CL_MEM_READ_WRITE);
    ws.gain.write(adaptive->gain);
    ws.prevEnergy.write(adaptive->energy);
  } else {
    // Unread by the kernel, but every argument needs a buffer.
    reserveBuffer(ws.gain, dev, sizeof(float), CL_MEM_READ_WRITE);
    reserveBuffer(ws.prevEnergy, dev, sizeof(float), CL_MEM_READ_WRITE);
  }
  static const FloaterAdaptive defaults;
  const FloaterAdaptive& a = adaptive ? *adaptive : defaults;
  const cl_int4 gdims{{grid.dims()[0], grid.dims()[1], grid.dims()[2], 0}};
  const cl_float4 gorigin{{grid.origin()[0], grid.origin()[1], grid.origin()[2], 0.0f}};
  const double floorDistance = s.stiffnessFloor * s.sigma;
  cl_kernel k = dev.kernel("volume_sampling.cl+random.cl+redistribute.cl", "floaters_step", dv.options);
  setKernelArgs(k, ws.soa[0], ws.soa[1], ws.soa[2], ws.soa[3], ws.soa[4], ws.soa[5], ws.soa[6], ws.sortedIndex,
                ws.blockStart, cl_int(grid.blocksPerRow()), cl_int(CellGrid::kBlock), cl_int(s.sameSideOnly ? 1 : 0), gdims,
                gorigin, cl_float(grid.cell()), *dv.values, dv.dims, dv.indexPerWindow, cl_float(s.sigma),
                cl_float(s.rate), cl_float(s.maxStep), cl_float(cotEnergySecondDerivative(floorDistance, s.sigma)),
                cl_float(floorDistance), cl_float(s.iso), cl_float(s.damping), cl_int(s.reprojections),
                cl_int(adaptive ? 1 : 0), ws.gain, ws.prevEnergy, cl_float(a.grow), cl_float(a.shrink),
                cl_float(a.minGain), cl_float(a.maxGain), ws.outPos,
                ws.outNormal, ws.outEnergy, ws.outMotion, cl_uint(n));
  dev.run(k, n);
  ws.hostPos.resize(n);
  ws.hostOutNormal.resize(n);
  ws.energy.resize(n);
  ws.motion.resize(n);
  ws.outPos.read(ws.hostPos);
  ws.outNormal.read(ws.hostOutNormal);
  ws.outEnergy.read(ws.energy);
  ws.outMotion.read(ws.motion);
  if (adaptive) {
    ws.gain.read(adaptive->gain);
    ws.prevEnergy.read(adaptive->energy);
  }
  for (size_t i = 0; i < n; ++i) {
    newPos[i] = Vec3f(ws.hostPos[i].s[0], ws.hostPos[i].s[1], ws.hostPos[i].s[2]);
    newNormal[i] = Vec3f(ws.hostOutNormal[i].s[0], ws.hostOutNormal[i].s[1], ws.hostOutNormal[i].s[2]);
  }
  // Host-side sums in fly order: the same total for any device.
  for (size_t i = 0; i < n; ++i) { r.energy += ws.energy[i]; r.meanMotion += ws.motion[i]; }
  r.energy *= 0.5;
  r.meanMotion /= double(n);
  return r;
}

}  // namespace vf
