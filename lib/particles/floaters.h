// One Jacobi step of Meyer et al.'s particle redistribution (thesis 4.2.1):
// the cotangent energy (eq. 4.1) between flies closer than σ, the repulsion
// velocity (4.3, 4.4), a move in the tangent plane (4.5) and a damped
// reprojection (4.6). Every fly's update reads only the previous positions,
// so the result is independent of thread count and of evaluation order.
// floatersStepReference is the plain C++ definition; floatersStepOpenCL
// (floaters_cl.cpp) runs kernels/redistribute.cl and must agree with it.
#pragma once
#include <vector>

#include "particles/cell_grid.h"
#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf {

class ComputeDevice;

struct FloaterSettings {
  double sigma = 0.0;        // radius of influence (window units)
  double rate = 0.5;         // gain on the diagonal Newton step: move = rate · v_t / Σ E''(r_ij)
  double maxStep = 0.0;      // longest move per step (window units)
  double stiffnessFloor = 0.5;  // pair distance (in σ) below which stiffness stops growing
  double iso = 0.5;          // normalised iso-value
  double damping = 0.5;      // reprojection scale (thesis: 1 oscillates)
  int reprojections = 1;     // reprojection iterations per step
  // Ignore neighbours whose normal faces away (n_i·n_j < 0): across a sheet
  // thinner than σ (a rib's cortex, a leaf) they are on the other surface.
  bool sameSideOnly = false;
};

// The per-fly adaptive step (DistributeFloaters' default schedule): every fly
// keeps its own gain, which grows while the fly's energy falls from one step
// to the next and shrinks when it rises, as Teem's pull adapts each point's
// step. A fly reads and writes only its own entries, so the step stays
// Jacobi. Sized to the swarm; energy starts at +∞ (the first step grows).
struct FloaterAdaptive {
  std::vector<float> gain;    // per fly, replaces FloaterSettings::rate
  std::vector<float> energy;  // per fly, Σ_j E_ij of the previous step
  float grow = 1.2f, shrink = 0.5f, minGain = 0.02f, maxGain = 1.0f;
  void reset(size_t flies, float gain0);
};

// The gain for a fly whose energy went from `before` to `now`. Falling by
// less than a part in 10⁴ counts as rising: the float kernel and the double
// reference then agree on every fly that is not exactly at that margin.
inline float adaptGain(const FloaterAdaptive& a, float gain, double before, double now) {
  const float g = now < before * (1.0 - 1e-4) ? gain * a.grow : gain * a.shrink;
  return g < a.minGain ? a.minGain : (g > a.maxGain ? a.maxGain : g);
}

struct FloaterStepResult {
  double energy = 0.0;       // Σ_{i<j} E_ij before the step (eq. 4.2)
  double meanMotion = 0.0;   // mean distance moved (window units)
};

FloaterStepResult floatersStepReference(const FloaterSettings& s, const Volume& vol, const CellGrid& grid,
                                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal, int threads,
                                        FloaterAdaptive* adaptive = nullptr);
// With `adaptive`, its gain and energy are read and updated on the device.
FloaterStepResult floatersStepOpenCL(ComputeDevice& dev, const FloaterSettings& s, const Volume& vol,
                                     const CellGrid& grid, const std::vector<Vec3f>& pos,
                                     const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                                     std::vector<Vec3f>& newNormal, FloaterAdaptive* adaptive = nullptr);

// Steps a swarm with either schedule and owns what persists between steps
// (the neighbour grid, the output arrays, the per-fly gains). Shared by
// DistributeFloaters and ControlPopulation's redistribution rounds.
struct FloaterRun {
  FloaterSettings settings;
  bool adaptive = true;     // per-fly gains; false = settings.rate × rateDecay per step
  double rateDecay = 0.95;
  FloaterAdaptive state;    // gains of the flies, resized (reset) when the count changes
  CellGrid grid;
  std::vector<Vec3f> next, nextNormal;

  // One step on the device, or on the C++ reference when dev is null.
  FloaterStepResult step(Swarm& swarm, const Volume& vol, ComputeDevice* dev, int threads);
};

}  // namespace vf
