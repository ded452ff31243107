// DistributeFloaters (thesis 4.2.1, A.1.2): spreads the flies evenly over the
// iso-surface by Meyer et al.'s cotangent repulsion. Runs a fixed number of
// steps, or until the mean motion per step falls below a tolerance, or (steps
// negative) until max_steps. Each step rebuilds the shared neighbour grid and
// runs as an OpenCL kernel when a device is available, else the C++
// reference (they agree to float precision; see tests). schedule = "anneal"
// (default) decays one gain per step; schedule = "adaptive" gives every fly
// its own gain that grows while its energy falls, so it never freezes — but
// on the scans it ends less even after 25 and 100 steps than the annealed
// one (docs/redistribution.md has both measured), so it is what
// ControlPopulation uses between rounds, where new flies must still move.
#include <cmath>
#include <sstream>

#include "particles/cell_grid.h"
#include "core/text.h"
#include "particles/floaters.h"
#include "behaviours/surface_following.h"
#include "behaviours/behaviour.h"
#include "volume/volume.h"

namespace vf {
namespace {

class DistributeFloaters : public Behaviour {
 public:
  DistributeFloaters(Params& p, const BuildContext& c) {
    common_.read(p, c);
    sigma_ = p.getDouble("sigma", 0.0, "radius of influence σ (window units); 0 = √3·Δx of the locating step (figure 4.4)");
    sigmaMm_ = p.getDouble("sigma_mm", 0.0, "σ on the page instead, in mm at the scene's view and page (0 = off; not with 'sigma')");
    steps_ = p.getInt("steps", 25, -100000, 100000, "steps to run; negative = until max_steps or tolerance");
    maxSteps_ = p.getInt("max_steps", 1000, 1, 100000, "step limit when steps is negative");
    tolerance_ = p.getDouble("tolerance", 0.0, "stop when the mean motion per step falls below this fraction of σ (0 = off)");
    rate_ = p.getDouble("rate", 0.5, "gain on the diagonal Newton step (repulsion / summed pair stiffness); adaptive: every fly's first gain");
    schedule_ = p.getString("schedule", "anneal", "adaptive: a gain per fly, ×grow while its energy falls, ×shrink when it rises; anneal: one gain × rate_decay per step");
    rateDecay_ = p.getDouble("rate_decay", 0.95, "anneal: rate is multiplied by this after every step (1 = constant)");
    run_.state.grow = float(p.getDouble("grow", 1.2, "adaptive: gain factor after a step that lowered the fly's energy"));
    run_.state.shrink = float(p.getDouble("shrink", 0.5, "adaptive: gain factor after a step that raised it"));
    run_.state.minGain = float(p.getDouble("min_rate", 0.02, "adaptive: smallest gain"));
    run_.state.maxGain = float(p.getDouble("max_rate", 1.0, "adaptive: largest gain (1 = a full diagonal Newton step)"));
    s_.stiffnessFloor = p.getDouble("stiffness_floor", 0.5, "pair distance (fraction of σ) below which the Newton step stops shrinking");
    maxStepFraction_ = p.getDouble("max_step", 0.0, "longest move per step, fraction of the window; 0 = 0.25·σ");
    s_.sameSideOnly = p.getBool("same_side_only", false, "ignore neighbours whose normal faces away (other side of a thin sheet)");
    if (c.documenting) return;
    if (sigma_ < 0) p.fail("sigma", "'sigma' must be positive (or 0 for the default), got " + formatNumber(sigma_));
    sigmaMmSite_ = checkPageLength(p, "sigma", sigmaMm_);
    if (steps_ == 0) p.fail("steps", "'steps' must not be 0 (positive = that many, negative = until max_steps)");
    if (maxSteps_ <= 0) p.fail("max_steps", "'max_steps' must be positive");
    if (tolerance_ < 0) p.fail("tolerance", "'tolerance' must not be negative");
    if (!(rate_ > 0)) p.fail("rate", "'rate' must be positive");
    if (!(rateDecay_ > 0 && rateDecay_ <= 1)) p.fail("rate_decay", "'rate_decay' must be in (0, 1]");
    if (schedule_ != "adaptive" && schedule_ != "anneal")
      p.fail("schedule", "'schedule' must be \"adaptive\" or \"anneal\", got \"" + schedule_ + "\"");
    const auto& a = run_.state;
    if (!(a.grow >= 1)) p.fail("grow", "'grow' must be at least 1");
    if (!(a.shrink > 0 && a.shrink <= 1)) p.fail("shrink", "'shrink' must be in (0, 1]");
    if (!(a.minGain > 0 && a.minGain <= a.maxGain)) p.fail("min_rate", "'min_rate' must be positive and at most 'max_rate'");
    if (!(a.maxGain <= 2)) p.fail("max_rate", "'max_rate' must be at most 2 (a larger Newton step overshoots)");
    if (!(s_.stiffnessFloor > 0 && s_.stiffnessFloor < 1)) p.fail("stiffness_floor", "'stiffness_floor' must be in (0, 1)");
    if (maxStepFraction_ < 0) p.fail("max_step", "'max_step' must not be negative");
  }

  void prepare(const Volume& v, const ResourceLimits&) override { common_.prepare(v); }

  void init(Swarm& swarm, RunContext& ctx) override {
    s_.iso = common_.isoFor(swarm);
    s_.damping = common_.damping;
    s_.reprojections = common_.reprojections;
    s_.rate = rate_;
    double sigma = sigmaMm_ > 0 ? ctx.windowFromPageMm(sigmaMm_, sigmaMmSite_) : sigma_;
    if (sigma == 0.0) {
      const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * ctx.volume.meanVoxelInWindow();
      sigma = std::sqrt(3.0) * dx;
    }
    s_.sigma = sigma;
    s_.maxStep = maxStepFraction_ > 0 ? maxStepFraction_ : 0.25 * sigma;
    device_ = common_.device(ctx);
    run_.adaptive = schedule_ == "adaptive";
    run_.rateDecay = rateDecay_;
    run_.state.gain.clear();
    energies_.clear();
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    FloaterStepResult r = run_.step(swarm, ctx.volume, device_, ctx.threads);
    energies_.push_back(r.energy);
    lastMotion_ = r.meanMotion;
    ++done_steps_;
  }

  bool movesAlongSurface() const override { return true; }
  bool done() const override {
    if (steps_ > 0 && done_steps_ >= steps_) return true;
    if (steps_ < 0 && done_steps_ >= maxSteps_) return true;
    return tolerance_ > 0 && done_steps_ > 0 && lastMotion_ < tolerance_ * run_.settings.sigma;
  }

  double fractionDone() const override {
    return double(done_steps_) / double(steps_ > 0 ? steps_ : maxSteps_);
  }

  std::string report() const override {
    std::ostringstream o;
    o << done_steps_ << " " << schedule_ << " steps on " << (device_ ? "OpenCL" : "C++ reference") << ", σ="
      << run_.settings.sigma;
    if (!energies_.empty()) o << ", energy " << energies_.front() << " -> " << energies_.back();
    return o.str();
  }

  std::map<std::string, std::vector<double>> series() const override { return {{"energy", energies_}}; }

 private:
  SurfaceFollowing common_;
  double rateDecay_ = 0.95, rate_ = 0.5;
  double sigma_ = 0, sigmaMm_ = 0, tolerance_ = 0, maxStepFraction_ = 0, lastMotion_ = 0;
  int64_t steps_ = 25, maxSteps_ = 1000, done_steps_ = 0;
  std::string schedule_ = "anneal", sigmaMmSite_;
  FloaterRun run_;
  FloaterSettings& s_ = run_.settings;
  ComputeDevice* device_ = nullptr;
  std::vector<double> energies_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(DistributeFloaters, "DistributeFloaters",
                      "even redistribution by Meyer et al.'s cotangent repulsion on the iso-surface (4.2.1)");

}  // namespace vf
