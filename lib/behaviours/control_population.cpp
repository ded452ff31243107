// ControlPopulation (issue 12): rounds of population control (remove flies
// where they crowd, add where they are sparse; particles/population) each followed
// by DistributeFloaters steps at the adaptive per-fly gain, until a round
// changes almost nothing, then a few last steps. The target spacing h is in
// window units, or by default the spacing at which a hexagonal packing holds
// as many flies as a brute-force lattice of step Δx puts on a surface of
// random orientation (1.5 crossings per Δx², so h = Δx·√(4/(3√3)) ≈ 0.877Δx):
// the same number of flies on average, now independent of how the surface
// lies against the lattice. spacing_mm gives h on the page instead (mm at
// the scene's view), so the stipple tone stays when the camera zooms.
// After the last steps, `finish` passes of thinning and control with no
// step after them (docs/redistribution.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "behaviours/behaviour.h"
#include "core/text.h"
#include "behaviours/surface_following.h"
#include "core/parallel.h"
#include "core/random.h"
#include "surface/curvature.h"
#include "particles/population.h"
#include "particles/thin_pairs.h"
#include "particles/floaters.h"
#include "particles/random_walk.h"
#include "volume/volume.h"

namespace vf {
namespace {

const double kSpacingPerDx = std::sqrt(4.0 / (3.0 * std::sqrt(3.0)));

class ControlPopulation : public Behaviour {
 public:
  ControlPopulation(Params& p, const BuildContext& c) {
    common_.read(p, c, 6);
    spacing_ = p.getDouble("spacing", 0.0, "target spacing h (window units); 0 = 0.877·Δx of the locating step (as many flies as the lattice puts on a surface on average)");
    spacingMm_ = p.getDouble("spacing_mm", 0.0, "h on the page instead, in mm at the scene's view and page (0 = off; not with 'spacing'): the stipple tone then stays when the camera zooms");
    rounds_ = p.getInt("rounds", 10, 1, 1000, "most rounds of control, each followed by 'steps' redistribution steps");
    steps_ = p.getInt("steps", 8, 0, 10000, "DistributeFloaters steps after every round");
    finalSteps_ = p.getInt("final_steps", 20, 0, 10000, "redistribution steps once the population has settled");
    finish_ = p.getInt("finish", 8, 0, 100, "after the last steps, passes of: thin the pairs closer than min_distance·h, then one round of control with no step after it; then a last thinning (0 = off)");
    minDistance_ = p.getDouble("min_distance", 0.85, "finish: no two flies stay closer than this × h");
    settle_ = p.getDouble("settle", 0.0, "stop early when a round removes and adds at most this fraction of the flies (0 = run every round: later rounds still even the packing out)");
    s_.addBelow = p.getDouble("add", 0.9, "split flies whose density is below this fraction of a hexagonal packing's");
    s_.removeAbove = p.getDouble("remove", 1.1, "remove flies whose density is above this multiple of a hexagonal packing's");
    tiny_ = p.getString("tiny_components", "remove", "components smaller than h (specks of noise, below the stipple's resolution): remove them, or keep_one fly");
    sigmaPerSpacing_ = p.getDouble("sigma", 2.0, "redistribution radius σ as a multiple of h");
    jitter_ = p.getDouble("jitter", 0.6, "first, three random tangent moves of up to this × h that erase the locating lattice (0 = off)");
    curvatureDensity_ = p.getDouble("curvature_density", 0.0, 0.0, 100.0, "α: denser where the surface curves (Meyer et al. 2005): h_i = h / (1 + α·h·|κ|max), at least h/4; 0 = off. Above 0 the survey runs on the host; the floater steps keep σ = sigma·h");
    curvatureScale_ = p.getDouble("curvature_scale", 1.5, 0.0, 20.0, "curvature_density: Gaussian blur of the curvature field, voxels (as Curvature's 'scale')");
    if (c.documenting) return;
    if (spacing_ < 0) p.fail("spacing", "'spacing' must be positive (or 0 for the default), got " + formatNumber(spacing_));
    spacingMmSite_ = checkPageLength(p, "spacing", spacingMm_);
    if (rounds_ < 1 || rounds_ > 1000) p.fail("rounds", "'rounds' must be 1..1000");
    if (steps_ < 0 || steps_ > 10000) p.fail("steps", "'steps' must be 0..10000");
    if (finalSteps_ < 0 || finalSteps_ > 10000) p.fail("final_steps", "'final_steps' must be 0..10000");
    if (!(settle_ >= 0 && settle_ < 1)) p.fail("settle", "'settle' must be in [0, 1)");
    if (finish_ < 0 || finish_ > 100) p.fail("finish", "'finish' must be 0..100");
    if (!(minDistance_ > 0 && minDistance_ <= 1)) p.fail("min_distance", "'min_distance' must be in (0, 1] (times the spacing)");
    if (!(s_.addBelow > 0 && s_.addBelow < 1)) p.fail("add", "'add' must be in (0, 1)");
    if (!(s_.removeAbove > 1)) p.fail("remove", "'remove' must be above 1");
    if (tiny_ != "keep_one" && tiny_ != "remove")
      p.fail("tiny_components", "'tiny_components' must be \"keep_one\" or \"remove\", got \"" + tiny_ + "\"");
    if (!(sigmaPerSpacing_ >= 1 && sigmaPerSpacing_ <= 4)) p.fail("sigma", "'sigma' must be 1..4 (times the spacing)");
    if (!(jitter_ >= 0 && jitter_ <= 2)) p.fail("jitter", "'jitter' must be 0..2 (times the spacing)");
  }

  void prepare(const Volume& v, const ResourceLimits&) override { common_.prepare(v); }

  bool removesFlies() const override { return true; }

  void init(Swarm& swarm, RunContext& ctx) override {
    s_.iso = common_.isoFor(swarm);
    double h = spacingMm_ > 0 ? ctx.windowFromPageMm(spacingMm_, spacingMmSite_) : spacing_;
    if (h == 0.0) {
      const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * ctx.volume.meanVoxelInWindow();
      h = kSpacingPerDx * dx;
    }
    s_.spacing = h;
    s_.keepTiny = tiny_ == "keep_one";
    s_.seed = ctx.seed;
    s_.stream = streamId("ControlPopulation", ctx.swarmIndex);
    FloaterSettings& f = floaters_.settings;
    f.sigma = sigmaPerSpacing_ * h;
    f.maxStep = 0.25 * f.sigma;
    f.iso = s_.iso;
    f.damping = common_.damping;
    f.reprojections = common_.reprojections;
    floaters_.adaptive = true;
    floaters_.state.gain.clear();
    device_ = common_.device(ctx);
    if (curvatureDensity_ > 0) field_ = std::make_unique<CurvatureField>(ctx.session, ctx.volume, curvatureScale_, ctx.threads);
    round_ = 0;
    settled_ = false;
    finished_ = false;
    particles_.assign(1, double(swarm.size()));
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    if (round_ == 0 && jitter_ > 0) jitter(swarm, ctx);
    if (!settled_) {
      const size_t before = swarm.size();
      if (field_) flySpacings(swarm, ctx.threads);
      const PopulationRoundResult r =
          populationRound(s_, ctx.volume, swarm, uint64_t(round_), device_, ctx.threads, field_ ? &flyH_ : nullptr);
      ++round_;
      removed_ += r.removed + r.tinyRemoved;
      tinyRemoved_ += r.tinyRemoved;
      added_ += r.added;
      particles_.push_back(double(swarm.size()));
      const double changed = double(r.removed + r.tinyRemoved + r.added);
      settled_ = (settle_ > 0 && changed <= settle_ * double(before)) || round_ >= rounds_;
      redistribute(swarm, ctx, settled_ ? steps_ + finalSteps_ : steps_);
      if (settled_) finish(swarm, ctx);
    }
    finished_ = settled_;
  }

  bool done() const override { return finished_; }
  double fractionDone() const override { return double(round_) / double(rounds_); }

  std::string report() const override {
    std::ostringstream o;
    o << round_ << " rounds on " << (device_ ? "OpenCL" : "C++ reference") << ", h=" << s_.spacing << ", ";
    if (curvatureDensity_ > 0 && !flyH_.empty())
      o << "h_i " << *std::min_element(flyH_.begin(), flyH_.end()) << ".." << *std::max_element(flyH_.begin(), flyH_.end()) << ", ";
    o
      << removed_ << " removed (" << tinyRemoved_ << " on components smaller than h), " << added_ << " added, "
      << thinned_ << " thinned, " << particles_.front() << " -> " << particles_.back()
      << " flies";
    return o.str();
  }

  std::map<std::string, std::vector<double>> series() const override {
    return {{"energy", energies_}, {"particles", particles_}};
  }

 private:
  // Repulsion alone keeps the square lattice of a brute-force start where a
  // face lies along the grid (it is an equilibrium) and lattice-aligned
  // domains elsewhere; a few random moves first let the flies find a
  // hexagonal packing without that memory (Teem's puller starts random too).
  void jitter(Swarm& swarm, RunContext& ctx) {
    RandomWalkSettings w;
    w.maxStep = jitter_ * s_.spacing;
    w.iso = s_.iso;
    w.damping = common_.damping;
    w.reprojections = 3;
    w.seed = ctx.seed;
    std::vector<Vec3f> pos, normal;
    for (uint64_t k = 0; k < 3; ++k) {
      w.stream = streamId("ControlPopulation.jitter", ctx.swarmIndex * 16 + k);
      if (device_) randomStepOpenCL(*device_, w, ctx.volume, swarm.position, swarm.normal, pos, normal);
      else randomStepReference(w, ctx.volume, swarm.position, swarm.normal, pos, normal, ctx.threads);
      swarm.position.swap(pos);
      swarm.normal.swap(normal);
    }
  }

  // Meyer et al. 2005 let the spacing follow the radius of curvature; this
  // form keeps h on flat parts and tends to 1/(α|κ|) where h|κ| is large:
  // α flies per radian of the tightest bend. The floor h/4 bounds the
  // growth in flies (16× at most) against noisy curvature on scans.
  void flySpacings(const Swarm& swarm, int threads) {
    const size_t n = swarm.size();
    flyH_.resize(n);
    const double h = s_.spacing, alpha = curvatureDensity_;
    parallelFor(n, threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        const CurvatureData c = field_->at(Vec3d(swarm.position[i]), 0.0);
        const double k = std::max(std::abs(c.kappa1), std::abs(c.kappa2));
        flyH_[i] = float(std::max(h / (1.0 + alpha * h * k), 0.25 * h));
      }
    });
  }

  // The floater steps leave close pairs and lone flies where the surface is
  // narrower than a few h (twigs, rims, the two sides of thin sheets), and
  // the next round's control cannot clean them up for good when steps follow
  // it: they remake them. So the population is finished with no step after:
  // thinning removes the pairs, a round of control then fills the holes that
  // leaves (its new flies land at least 0.75h from every fly) and removes
  // crowds, and a last thinning takes the new flies that came too close.
  void finish(Swarm& swarm, RunContext& ctx) {
    if (finish_ == 0) return;
    // No step follows to spread a new fly from its parent, so its tries lie
    // a whole spacing out, clear of the thinning distance once projected.
    PopulationSettings s = s_;
    s.splitReach = std::max(1.0, minDistance_ + 0.15);
    for (int64_t k = 0; k < finish_; ++k) {
      thin(swarm, ctx);
      if (field_) flySpacings(swarm, ctx.threads);
      const PopulationRoundResult r =
          populationRound(s, ctx.volume, swarm, uint64_t(round_ + k), device_, ctx.threads, field_ ? &flyH_ : nullptr);
      removed_ += r.removed + r.tinyRemoved;
      tinyRemoved_ += r.tinyRemoved;
      added_ += r.added;
    }
    thin(swarm, ctx);
    particles_.push_back(double(swarm.size()));
  }

  void thin(Swarm& swarm, RunContext& ctx) {
    if (field_) flySpacings(swarm, ctx.threads);
    thinned_ += thinClosePairs(swarm, minDistance_, s_.spacing, ctx.threads, field_ ? &flyH_ : nullptr);
  }

  void redistribute(Swarm& swarm, RunContext& ctx, int64_t steps) {
    for (int64_t k = 0; k < steps; ++k) energies_.push_back(floaters_.step(swarm, ctx.volume, device_, ctx.threads).energy);
  }

  SurfaceFollowing common_;
  PopulationSettings s_;
  FloaterRun floaters_;
  std::string tiny_, spacingMmSite_;
  double curvatureDensity_ = 0, curvatureScale_ = 1.5;
  std::unique_ptr<CurvatureField> field_;
  std::vector<float> flyH_;
  double spacing_ = 0, spacingMm_ = 0, settle_ = 0.0, sigmaPerSpacing_ = 2.0, jitter_ = 0.6;
  int64_t rounds_ = 10, steps_ = 8, finalSteps_ = 20, round_ = 0, finish_ = 8;
  double minDistance_ = 0.85;
  size_t removed_ = 0, added_ = 0, tinyRemoved_ = 0, thinned_ = 0;
  bool settled_ = false, finished_ = false;
  ComputeDevice* device_ = nullptr;
  std::vector<double> energies_, particles_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(ControlPopulation, "ControlPopulation",
                      "removes flies where they crowd and adds them in holes until the spacing is even (issue 12)");

}  // namespace vf
