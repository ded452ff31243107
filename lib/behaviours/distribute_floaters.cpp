// DistributeFloaters (thesis 4.2.1, A.1.2): spreads the flies evenly over the
// iso-surface by Meyer et al.'s cotangent repulsion. Runs a fixed number of
// steps, or until the mean motion per step falls below a tolerance, or (steps
// negative) until max_steps. Each step rebuilds the shared neighbour grid and
// runs as an OpenCL kernel when a device is available, else the C++
// reference (they agree to float precision; see tests).
#include <cmath>
#include <sstream>

#include "neighbours/cell_grid.h"
#include "redistribution/floaters.h"
#include "behaviours/surface_following.h"
#include "behaviours/behaviour.h"
#include "volume/volume.h"

namespace vf {
namespace {

class DistributeFloaters : public Behaviour {
 public:
  DistributeFloaters(Params& p, const BuildContext& c) {
    common_.read(p, c);
    sigma_ = p.getDouble("sigma", 0.0, "radius of influence σ; 0 = √3·Δx of the locating step (figure 4.4)");
    steps_ = p.getInt("steps", 25, "steps to run; negative = until max_steps or tolerance");
    maxSteps_ = p.getInt("max_steps", 1000, "step limit when steps is negative");
    tolerance_ = p.getDouble("tolerance", 0.0, "stop when the mean motion per step falls below this fraction of σ (0 = off)");
    rate_ = p.getDouble("rate", 0.5, "gain on the diagonal Newton step (repulsion / summed pair stiffness)");
    rateDecay_ = p.getDouble("rate_decay", 0.95, "rate is multiplied by this after every step (annealing; 1 = constant)");
    s_.stiffnessFloor = p.getDouble("stiffness_floor", 0.5, "pair distance (fraction of σ) below which the Newton step stops shrinking");
    maxStepFraction_ = p.getDouble("max_step", 0.0, "longest move per step, fraction of the window; 0 = 0.25·σ");
    s_.sameSideOnly = p.getBool("same_side_only", false, "ignore neighbours whose normal faces away (other side of a thin sheet)");
    if (c.documenting) return;
    if (sigma_ < 0) p.fail("sigma", "'sigma' must be positive (or 0 for the default), got " + std::to_string(sigma_));
    if (steps_ == 0) p.fail("steps", "'steps' must not be 0 (positive = that many, negative = until max_steps)");
    if (maxSteps_ <= 0) p.fail("max_steps", "'max_steps' must be positive");
    if (tolerance_ < 0) p.fail("tolerance", "'tolerance' must not be negative");
    if (!(rate_ > 0)) p.fail("rate", "'rate' must be positive");
    if (!(rateDecay_ > 0 && rateDecay_ <= 1)) p.fail("rate_decay", "'rate_decay' must be in (0, 1]");
    if (!(s_.stiffnessFloor > 0 && s_.stiffnessFloor < 1)) p.fail("stiffness_floor", "'stiffness_floor' must be in (0, 1)");
    if (maxStepFraction_ < 0) p.fail("max_step", "'max_step' must not be negative");
  }

  void prepare(const Volume& v) override { common_.prepare(v); }

  void init(Swarm& swarm, RunContext& ctx) override {
    s_.iso = common_.isoFor(swarm);
    s_.damping = common_.damping;
    s_.reprojections = common_.reprojections;
    s_.rate = rate_;
    double sigma = sigma_;
    if (sigma == 0.0) {
      const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * ctx.volume.meanVoxelInWindow();
      sigma = std::sqrt(3.0) * dx;
    }
    s_.sigma = sigma;
    s_.maxStep = maxStepFraction_ > 0 ? maxStepFraction_ : 0.25 * sigma;
    device_ = common_.device(ctx);
    energies_.clear();
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    grid_.build(swarm.position, float(s_.sigma), ctx.threads);
    FloaterStepResult r = device_
        ? floatersStepOpenCL(*device_, s_, ctx.volume, grid_, swarm.position, swarm.normal, next_, nextNormal_)
        : floatersStepReference(s_, ctx.volume, grid_, swarm.position, swarm.normal, next_, nextNormal_, ctx.threads);
    swarm.position.swap(next_);
    swarm.normal.swap(nextNormal_);
    energies_.push_back(r.energy);
    s_.rate *= rateDecay_;
    lastMotion_ = r.meanMotion;
    ++done_steps_;
  }

  bool done() const override {
    if (steps_ > 0 && done_steps_ >= steps_) return true;
    if (steps_ < 0 && done_steps_ >= maxSteps_) return true;
    return tolerance_ > 0 && done_steps_ > 0 && lastMotion_ < tolerance_ * s_.sigma;
  }

  double fractionDone() const override {
    return double(done_steps_) / double(steps_ > 0 ? steps_ : maxSteps_);
  }

  std::string report() const override {
    std::ostringstream o;
    o << done_steps_ << " steps on " << (device_ ? "OpenCL" : "C++ reference") << ", σ=" << s_.sigma;
    if (!energies_.empty()) o << ", energy " << energies_.front() << " -> " << energies_.back();
    return o.str();
  }

  std::map<std::string, std::vector<double>> series() const override { return {{"energy", energies_}}; }

 private:
  SurfaceFollowing common_;
  double rateDecay_ = 0.95, rate_ = 0.5;
  double sigma_ = 0, tolerance_ = 0, maxStepFraction_ = 0, lastMotion_ = 0;
  int64_t steps_ = 25, maxSteps_ = 1000, done_steps_ = 0;
  FloaterSettings s_;
  ComputeDevice* device_ = nullptr;
  CellGrid grid_;
  std::vector<Vec3f> next_, nextNormal_;
  std::vector<double> energies_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(DistributeFloaters, "DistributeFloaters",
                      "even redistribution by Meyer et al.'s cotangent repulsion on the iso-surface (4.2.1)");

}  // namespace vf
