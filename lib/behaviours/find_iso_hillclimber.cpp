// FindIsoHillclimber (thesis 4.1.1, A.1.2): local search for the iso-surface.
// Each step a fly moves along the gradient when its value is below the
// iso-value and against it when above, by at most `step` (and never past the
// linear estimate of the crossing). A fly has converged when its estimated
// distance |F|/|∇F| is below `tolerance` voxels. Flies in flat regions
// (no usable gradient) or still unconverged after max_steps — stuck at local
// extrema — are counted and removed or kept as `remove_stuck` says.
#include <cmath>
#include <sstream>

#include "core/parallel.h"
#include "behaviours/behaviour.h"
#include "behaviours/iso_param.h"
#include "volume/volume.h"

namespace vf {
namespace {

class FindIsoHillclimber : public Behaviour {
 public:
  FindIsoHillclimber(Params& p, const BuildContext& c) {
    iso_ = IsoParam::read(p, "iso", "required: iso-value to seek");
    stepVoxels_ = p.getDouble("step", 0.5, "longest move per step, in voxels");
    tolerance_ = p.getDouble("tolerance", 0.05, "converged when |F|/|∇F| is below this many voxels");
    maxSteps_ = p.getInt("max_steps", 200, 1, 100000, "steps before the unconverged flies count as stuck");
    removeStuck_ = p.getBool("remove_stuck", true, "remove flies that are stuck (flat regions, local extrema)");
    if (c.documenting) return;
    if (!iso_.given) p.fail("iso", "missing required key 'iso'");
    if (!(stepVoxels_ > 0)) p.fail("step", "'step' must be positive");
    if (!(tolerance_ > 0)) p.fail("tolerance", "'tolerance' must be positive");
    if (maxSteps_ <= 0) p.fail("max_steps", "'max_steps' must be positive");
  }

  void prepare(const Volume& v, const ResourceLimits&) override {
    isoValue_ = iso_.resolve(v);
    isoName_ = iso_.describe(v);
  }

  bool removesFlies() const override { return removeStuck_; }

  void init(Swarm& swarm, RunContext& ctx) override {
    voxel_ = ctx.volume.meanVoxelInWindow();
    state_.assign(swarm.size(), kMoving);
    steps_ = 0;
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    const Volume& vol = ctx.volume;
    const double maxMove = stepVoxels_ * voxel_, tol = tolerance_ * voxel_;
    // A gradient this small means no direction to follow (flat region).
    const double flat = 1e-6 / voxel_;
    parallelFor(swarm.size(), ctx.threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        if (state_[i] != kMoving) continue;
        Vec3d p(swarm.position[i]);
        Vec3d g;
        const double f = vol.surfaceSample(p, g) - isoValue_;
        const double len = g.length();
        if (len < flat) { state_[i] = kFlat; continue; }
        const double dist = std::abs(f) / len;
        swarm.normal[i] = Vec3f(-g / len);
        if (dist < tol) { state_[i] = kConverged; continue; }
        // Below the iso-value climb the gradient, above descend it.
        const double move = std::min(maxMove, dist);
        p += g * ((f < 0 ? move : -move) / len);
        swarm.position[i] = Vec3f(p);
      }
    });
    ++steps_;
    bool moving = false;
    for (uint8_t s : state_) moving |= s == kMoving;
    if (!moving || steps_ >= maxSteps_) finish(swarm);
  }

  bool done() const override { return finished_; }
  double fractionDone() const override { return double(steps_) / double(maxSteps_); }

  std::string report() const override {
    std::ostringstream o;
    o << "iso " << isoName_ << ": " << converged_ << " converged, " << flat_ << " in flat regions, " << unconverged_
      << " stuck after " << steps_ << " steps" << (removeStuck_ ? " (removed)" : " (kept)");
    return o.str();
  }

 private:
  enum : uint8_t { kMoving, kConverged, kFlat };

  void finish(Swarm& swarm) {
    std::vector<uint8_t> keep(state_.size());
    for (size_t i = 0; i < state_.size(); ++i) {
      converged_ += state_[i] == kConverged;
      flat_ += state_[i] == kFlat;
      unconverged_ += state_[i] == kMoving;
      keep[i] = state_[i] == kConverged || !removeStuck_;
    }
    if (removeStuck_) swarm.compact(keep);
    swarm.isoNormalised = isoValue_;
    swarm.isoName = isoName_;
    finished_ = true;
  }

  IsoParam iso_;
  std::string isoName_;
  double isoValue_ = 0.5, stepVoxels_ = 0.5, tolerance_ = 0.05, voxel_ = 0.01;
  int64_t maxSteps_ = 200, steps_ = 0;
  bool removeStuck_ = true, finished_ = false;
  size_t converged_ = 0, flat_ = 0, unconverged_ = 0;
  std::vector<uint8_t> state_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(FindIsoHillclimber, "FindIsoHillclimber",
                      "local search: flies climb or descend the gradient to the iso-value (4.1.1)");

}  // namespace vf
