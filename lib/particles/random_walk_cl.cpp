// The OpenCL random walk: kernels/random_walk.cl draws the same
// counter-based numbers as the reference. RandomWalkOnDevice keeps the flies
// in device buffers across steps (ping-pong), so a behaviour pays for one
// upload and one download, not two copies per step.
#include "particles/device_volume.h"
#include "particles/random_walk.h"

namespace vf {

struct RandomWalkOnDevice::State {
  ComputeDevice* dev;
  DeviceVolume volume;
  DeviceBuffer pos[2], normal[2], motion;
  int current = 0;
  size_t n = 0;
};

RandomWalkOnDevice::RandomWalkOnDevice(ComputeDevice& dev, const Volume& vol, const std::vector<Vec3f>& pos,
                                       const std::vector<Vec3f>& normal)
    : state_(new State) {
  State& st = *state_;
  st.dev = &dev;
  st.volume = deviceVolume(dev, vol);
  st.n = pos.size();
  std::vector<cl_float4> p4(st.n), n4(st.n);
  for (size_t i = 0; i < st.n; ++i) {
    p4[i] = {{pos[i][0], pos[i][1], pos[i][2], 0.0f}};
    n4[i] = {{normal[i][0], normal[i][1], normal[i][2], 0.0f}};
  }
  st.pos[0] = DeviceBuffer::copyOf(dev, p4);
  st.normal[0] = DeviceBuffer::copyOf(dev, n4);
  st.pos[1] = DeviceBuffer(dev, st.n * sizeof(cl_float4));
  st.normal[1] = DeviceBuffer(dev, st.n * sizeof(cl_float4));
  st.motion = DeviceBuffer(dev, st.n * sizeof(float));
}

RandomWalkOnDevice::~RandomWalkOnDevice() = default;

void RandomWalkOnDevice::step(const RandomWalkSettings& s) {
  State& st = *state_;
  if (st.n == 0) return;
  const int in = st.current, out = 1 - in;
  cl_kernel k = st.dev->kernel("volume_sampling.cl+random.cl+random_walk.cl", "random_walk_step", st.volume.options);
  setKernelArgs(k, st.pos[in], st.normal[in], cl_ulong(s.seed), cl_ulong(s.stream), *st.volume.values, st.volume.dims,
                st.volume.indexPerWindow, cl_float(s.maxStep), cl_float(s.iso), cl_float(s.damping),
                cl_int(s.reprojections), st.pos[out], st.normal[out], st.motion, cl_uint(st.n));
  st.dev->run(k, st.n);
  st.current = out;
}

double RandomWalkOnDevice::download(std::vector<Vec3f>& pos, std::vector<Vec3f>& normal) {
  State& st = *state_;
  pos.resize(st.n);
  normal.resize(st.n);
  if (st.n == 0) return 0.0;
  std::vector<cl_float4> p4(st.n), n4(st.n);
  std::vector<float> motion(st.n);
  st.pos[st.current].read(p4);
  st.normal[st.current].read(n4);
  st.motion.read(motion);
  double total = 0.0;
  for (size_t i = 0; i < st.n; ++i) {
    pos[i] = Vec3f(p4[i].s[0], p4[i].s[1], p4[i].s[2]);
    normal[i] = Vec3f(n4[i].s[0], n4[i].s[1], n4[i].s[2]);
    total += motion[i];
  }
  return total / double(st.n);
}

double randomStepOpenCL(ComputeDevice& dev, const RandomWalkSettings& s, const Volume& vol,
                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal) {
  RandomWalkOnDevice walk(dev, vol, pos, normal);
  walk.step(s);
  return walk.download(newPos, newNormal);
}

}  // namespace vf
