// DistributeRandom (thesis 4.2, A.1.2): cheap removal of the brute-force
// lattice pattern by moving every fly a random distance (up to max_step) in a
// random tangent direction for a number of steps, reprojecting each time. No
// even distribution is promised. OpenCL kernel when a device is available,
// else the C++ reference; the random numbers depend only on (seed, step, fly).
#include <sstream>

#include "compute/opencl.h"
#include "core/error.h"
#include "core/random.h"
#include "redistribution/random_walk.h"
#include "swarm/plugin.h"
#include "volume/volume.h"

namespace vf {
namespace {

class DistributeRandom : public Behaviour {
 public:
  DistributeRandom(Params& p, const BuildContext& c) {
    iso_ = p.getIsoText("iso", "", "iso-value (default: the one that located the swarm)");
    steps_ = p.getInt("steps", 25, "number of steps");
    maxStepFraction_ = p.getDouble("max_step", 0.0, "longest move per step, fraction of the window; 0 = 0.5·Δx");
    s_.damping = p.getDouble("damping", 0.5, "reprojection scale (eq. 4.6)");
    s_.reprojections = int(p.getInt("reprojections", 1, "reprojection iterations per step"));
    backendName_ = p.getString("backend", "", "auto, opencl or reference (default: the command's --backend)");
    if (c.documenting()) return;
    if (!iso_.empty()) isoValue_ = parseIso(p, "iso", iso_, *c.volume);
    if (steps_ <= 0) p.fail("steps", "'steps' must be positive, got " + std::to_string(steps_));
    if (maxStepFraction_ < 0) p.fail("max_step", "'max_step' must not be negative");
    if (!(s_.damping > 0 && s_.damping <= 1)) p.fail("damping", "'damping' must be in (0, 1]");
    if (s_.reprojections < 0 || s_.reprojections > 20) p.fail("reprojections", "'reprojections' must be 0..20");
    if (!backendName_.empty()) {
      try { backend_ = parseBackend(backendName_); } catch (const Error& e) { p.fail("backend", e.what()); }
    }
    voxel_ = c.volume->meanVoxelInWindow();
    where_ = p.location("") + ": " + p.where();
  }

  void init(Swarm& swarm, RunContext& ctx) override {
    if (iso_.empty()) {
      if (swarm.isoNormalised < 0)
        badInput(where_ + ": no iso-value: give 'iso' (the swarm was not located by InitIsoBruteforce)");
      isoValue_ = swarm.isoNormalised;
    }
    s_.iso = isoValue_;
    const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * voxel_;
    s_.maxStep = maxStepFraction_ > 0 ? maxStepFraction_ : 0.5 * dx;
    s_.seed = ctx.seed;
    device_ = acquireDevice(backendName_.empty() ? ctx.backend : backend_, ctx.device);
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    s_.stream = streamId("DistributeRandom", ctx.swarmIndex * 1000003ULL + uint64_t(done_));
    motion_ = device_ ? randomStepOpenCL(*device_, s_, ctx.volume, swarm.position, swarm.normal, next_, nextNormal_)
                      : randomStepReference(s_, ctx.volume, swarm.position, swarm.normal, next_, nextNormal_, ctx.threads);
    swarm.position.swap(next_);
    swarm.normal.swap(nextNormal_);
    ++done_;
  }

  bool done() const override { return done_ >= steps_; }
  std::string report() const override {
    std::ostringstream o;
    o << done_ << " steps on " << (device_ ? "OpenCL" : "C++ reference") << ", last mean move " << motion_;
    return o.str();
  }

 private:
  std::string iso_, backendName_, where_;
  double isoValue_ = -1, maxStepFraction_ = 0, voxel_ = 0.01, motion_ = 0;
  int64_t steps_ = 25, done_ = 0;
  RandomWalkSettings s_;
  Backend backend_ = Backend::Auto;
  ComputeDevice* device_ = nullptr;
  std::vector<Vec3f> next_, nextNormal_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(DistributeRandom, "DistributeRandom",
                      "random tangent-plane moves that break up the lattice pattern (4.2)");

}  // namespace vf
