// DistributeRandom (thesis 4.2, A.1.2): cheap removal of the brute-force
// lattice pattern by moving every fly a random distance (up to max_step) in a
// random tangent direction for a number of steps, reprojecting each time. No
// even distribution is promised. OpenCL kernel when a device is available,
// else the C++ reference; the random numbers depend only on (seed, step, fly).
#include <memory>
#include <sstream>

#include "core/random.h"
#include "particles/random_walk.h"
#include "behaviours/surface_following.h"
#include "behaviours/behaviour.h"
#include "volume/volume.h"

namespace vf {
namespace {

class DistributeRandom : public Behaviour {
 public:
  DistributeRandom(Params& p, const BuildContext& c) {
    common_.read(p, c);
    steps_ = p.getInt("steps", 25, 1, 100000, "number of steps");
    maxStepFraction_ = p.getDouble("max_step", 0.0, "longest move per step, fraction of the window; 0 = 0.5·Δx");
    if (c.documenting) return;
    if (steps_ <= 0) p.fail("steps", "'steps' must be positive, got " + std::to_string(steps_));
    if (maxStepFraction_ < 0) p.fail("max_step", "'max_step' must not be negative");
  }

  void prepare(const Volume& v, const ResourceLimits&) override {
    common_.prepare(v);
    voxel_ = v.meanVoxelInWindow();
  }

  void init(Swarm& swarm, RunContext& ctx) override {
    s_.iso = common_.isoFor(swarm);
    s_.damping = common_.damping;
    s_.reprojections = common_.reprojections;
    const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * voxel_;
    s_.maxStep = maxStepFraction_ > 0 ? maxStepFraction_ : 0.5 * dx;
    s_.seed = ctx.seed;
    device_ = common_.device(ctx);
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    s_.stream = streamId("DistributeRandom", ctx.swarmIndex * 1000003ULL + uint64_t(done_));
    ++done_;
    if (device_) {
      // The flies stay on the device between steps; the swarm is written
      // back after the last one.
      if (!onDevice_) onDevice_ = std::make_unique<RandomWalkOnDevice>(*device_, ctx.volume, swarm.position, swarm.normal);
      onDevice_->step(s_);
      if (done()) {
        motion_ = onDevice_->download(swarm.position, swarm.normal);
        onDevice_.reset();
      }
      return;
    }
    motion_ = randomStepReference(s_, ctx.volume, swarm.position, swarm.normal, next_, nextNormal_, ctx.threads);
    swarm.position.swap(next_);
    swarm.normal.swap(nextNormal_);
  }

  bool movesAlongSurface() const override { return true; }
  bool done() const override { return done_ >= steps_; }
  double fractionDone() const override { return double(done_) / double(steps_); }
  std::string report() const override {
    std::ostringstream o;
    o << done_ << " steps on " << (device_ ? "OpenCL" : "C++ reference") << ", last mean move " << motion_;
    return o.str();
  }

 private:
  SurfaceFollowing common_;
  double maxStepFraction_ = 0, voxel_ = 0.01, motion_ = 0;
  int64_t steps_ = 25, done_ = 0;
  RandomWalkSettings s_;
  ComputeDevice* device_ = nullptr;
  std::vector<Vec3f> next_, nextNormal_;
  std::unique_ptr<RandomWalkOnDevice> onDevice_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(DistributeRandom, "DistributeRandom",
                      "random tangent-plane moves that break up the lattice pattern (4.2)");

}  // namespace vf
