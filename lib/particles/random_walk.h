// One step of the random redistribution (thesis 4.2, A.1.2): every fly moves
// a random distance up to maxStep in a random direction of its tangent plane,
// then is reprojected onto the surface. The random numbers are a function of
// (seed, step, fly index) only. randomStepReference is the C++ definition;
// randomStepOpenCL runs kernels/random_walk.cl and must agree with it.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "volume/volume.h"

namespace vf {

class ComputeDevice;

struct RandomWalkSettings {
  double maxStep = 0.0;  // window units
  double iso = 0.5;      // normalised
  double damping = 0.5;
  int reprojections = 1;
  uint64_t seed = 1, stream = 0;  // stream already includes the step number
};

// Uniform direction angle and distance fraction for fly i: shared by both
// paths so they draw the same numbers.
void randomWalkDraw(const RandomWalkSettings& s, uint64_t i, double& angle, double& fraction);

double randomStepReference(const RandomWalkSettings& s, const Volume& vol, const std::vector<Vec3f>& pos,
                           const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                           std::vector<Vec3f>& newNormal, int threads);
double randomStepOpenCL(ComputeDevice& dev, const RandomWalkSettings& s, const Volume& vol,
                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal);

// Several steps with the flies kept on the device in between: the random
// walk needs no host work per step, and the copies would otherwise cost as
// much as the kernel. upload, step as often as needed, download.
class RandomWalkOnDevice {
 public:
  RandomWalkOnDevice(ComputeDevice& dev, const Volume& vol, const std::vector<Vec3f>& pos,
                     const std::vector<Vec3f>& normal);
  ~RandomWalkOnDevice();
  void step(const RandomWalkSettings& s);
  // Copies the flies back; returns the last step's mean motion.
  double download(std::vector<Vec3f>& pos, std::vector<Vec3f>& normal);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vf
