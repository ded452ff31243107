// SmoothField (thesis 5.3.2, A.1.2 BSmoothField, B.1.1): initialises the
// cross-field d1, d2 from the principal directions k1, k2 and smooths it by
// eq. 5.14, a ρ-weighted average over each fly's immediate neighbours after
// rotating their directions into its tangent plane. Runs `steps` steps, or
// (negative) until the smoothness figure stops improving, up to max_steps.
// The flies do not move, so the neighbour grid is built once. Each step runs
// as an OpenCL kernel when a device is available, else the C++ reference
// (they agree to float precision; see tests/test_smooth_field.cpp).
//
// Reads k1 (and k2 when filled) and rho from the Curvature behaviour (or
// kappa1, kappa2 when given its own `epsilon`); fills d1 and d2 = n × d1.
// series()["smoothness"] holds the figure before the first step and after
// every step (docs/smoothing.md).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "behaviours/behaviour.h"
#include "compute/opencl.h"
#include "core/error.h"
#include "core/parallel.h"
#include "particles/cell_grid.h"
#include "surface/smooth_field.h"
#include "volume/volume.h"

namespace vf {
namespace {

class SmoothField : public Behaviour {
 public:
  SmoothField(Params& p, const BuildContext& c) {
    steps_ = p.getInt("steps", 20, -100000, 100000, "smoothing steps (B.2.2 uses 20); negative = until the smoothness figure stops "
                                   "improving by `tolerance`, at most max_steps");
    maxSteps_ = p.getInt("max_steps", 200, 1, 100000, "step limit when steps is negative");
    tolerance_ = p.getDouble("tolerance", 0.01, "with negative steps: stop once a step lowers the smoothness figure "
                                                "by less than this fraction of it");
    radius_ = p.getDouble("radius", 0.0, "neighbourhood radius (window units); 0 = DistributeFloaters' σ, "
                                         "√3·Δx of the locating step (2·√3 voxels if unknown)");
    epsilon_ = p.getDouble("epsilon", 0.0, "0 = use the swarm's rho (Curvature's eq. 5.11); > 0 = recompute ρ "
                                           "from kappa1, kappa2 with this flatness threshold ε (1/window units)");
    rhoFloor_ = p.getDouble("rho_floor", 0.0, "weights ρ below this count as this; 0 = the thesis (flies with "
                                              "ρ = 0 lend no direction, so a region of them keeps its initial field)");
    initialise_ = p.getBool("initialise", true, "start from d1 = k1, d2 = k2 (the thesis); false = continue "
                                                "smoothing the swarm's d1/d2 from an earlier SmoothField");
    backendName_ = p.getString("backend", "", "auto, opencl or reference (default: the command's --backend)");
    if (c.documenting) return;
    if (steps_ == 0) p.fail("steps", "'steps' must not be 0 (positive = that many, negative = until it stops improving)");
    if (maxSteps_ <= 0) p.fail("max_steps", "'max_steps' must be positive");
    if (!(tolerance_ >= 0 && tolerance_ < 1)) p.fail("tolerance", "'tolerance' must be in [0, 1)");
    if (!(radius_ >= 0)) p.fail("radius", "'radius' must be positive (or 0 for the default)");
    if (!(rhoFloor_ >= 0 && rhoFloor_ <= 1)) p.fail("rho_floor", "'rho_floor' must be in [0, 1]");
    if (!(epsilon_ >= 0)) p.fail("epsilon", "'epsilon' must be positive (or 0 to use the swarm's rho)");
    if (!backendName_.empty()) {
      try {
        backend_ = parseBackend(backendName_);
      } catch (const Error& e) {
        p.fail("backend", e.what());
      }
    }
  }

  std::vector<FieldNeed> needs() const override {
    std::vector<FieldNeed> n;
    if (initialise_) n.push_back({"k1", "SmoothField"});
    else n.push_back({"d1", "SmoothField with initialise = false"});
    if (epsilon_ > 0) {
      n.push_back({"kappa1", "SmoothField with its own epsilon"});
      n.push_back({"kappa2", "SmoothField with its own epsilon"});
    } else {
      n.push_back({"rho", "SmoothField"});
    }
    return n;
  }
  std::vector<std::string> fills() const override { return {"d1", "d2"}; }

  void init(Swarm& swarm, RunContext& ctx) override {
    const size_t n = swarm.size();
    figures_.clear();
    pairs_ = 0;
    doneSteps_ = 0;
    finished_ = false;
    device_.reset();
    if (initialise_) {
      swarm.require("k1", "SmoothField");
    } else {
      swarm.require("d1", "SmoothField with initialise = false");
    }
    if (epsilon_ > 0) {
      swarm.require("kappa1", "SmoothField with its own epsilon");
      swarm.require("kappa2", "SmoothField with its own epsilon");
    } else {
      swarm.require("rho", "SmoothField");
    }
    if (n == 0) {  // nothing to smooth; the fields still count as filled
      if (initialise_) swarm.fill(swarm.d1, Vec3f(0.0f));
      swarm.fill(swarm.d2, Vec3f(0.0f));
      figures_ = {0.0};
      finished_ = true;
      return;
    }
    rho_.resize(n);
    if (epsilon_ > 0) {
      parallelFor(n, ctx.threads, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i)
          rho_[i] = float(crossfield::fieldReliability(swarm.kappa1[i], swarm.kappa2[i], epsilon_));
      });
    } else {
      for (size_t i = 0; i < n; ++i) {
        const float r = swarm.rho[i];
        rho_[i] = std::isfinite(r) ? std::clamp(r, 0.0f, 1.0f) : 0.0f;
      }
    }
    if (rhoFloor_ > 0)
      for (auto& r : rho_) r = std::max(r, float(rhoFloor_));
    s_.radius = radius_;
    if (s_.radius == 0.0) {
      const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * ctx.volume.meanVoxelInWindow();
      s_.radius = std::sqrt(3.0) * dx;
    }
    if (initialise_) {
      const bool haveK2 = swarm.k2.filled() && swarm.k2.values.size() == n;
      swarm.fill(swarm.d1, Vec3f(0.0f));
      parallelFor(n, ctx.threads, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i)
          swarm.d1[i] = Vec3f(crossfield::initialDirection(Vec3d(swarm.k1[i]), haveK2 ? Vec3d(swarm.k2[i]) : Vec3d(0.0),
                                                           Vec3d(swarm.normal[i])));
      });
    } else {
      // An earlier field, brought back into the tangent planes and to unit length.
      parallelFor(n, ctx.threads, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
          const Vec3d ni(swarm.normal[i]);
          swarm.d1[i] = Vec3f(crossfield::tangentUnit(Vec3d(swarm.d1[i]), ni, crossfield::fixedTangent(ni)));
        }
      });
    }
    swarm.fill(swarm.d2, Vec3f(0.0f));
    crossFieldSecond(swarm.normal, swarm.d1.values, swarm.d2.values, ctx.threads);
    grid_.build(swarm.position, float(s_.radius), ctx.threads);
    ComputeDevice* dev = acquireDevice(ctx.session, backendName_.empty() ? ctx.backend : backend_, ctx.device);
    if (dev) {
      device_ = std::make_unique<SmoothFieldDevice>(*dev, s_, grid_, swarm.position, swarm.normal, rho_, ctx.threads);
      device_->setField(swarm.d1.values);
    }
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    const SmoothFieldStepResult r = run(swarm, ctx, true);
    swarm.d1.values.swap(next_);
    if (!device_) crossFieldSecond(swarm.normal, swarm.d1.values, swarm.d2.values, ctx.threads);
    figures_.push_back(r.smoothness);
    pairs_ = r.pairs;
    ++doneSteps_;
    finished_ = stopHere();
    // The figure after the last step, so the series ends where the field is.
    if (finished_) figures_.push_back(run(swarm, ctx, false).smoothness);
  }

  bool done() const override { return finished_; }

  double fractionDone() const override {
    return std::min(1.0, double(doneSteps_) / double(steps_ > 0 ? steps_ : maxSteps_));
  }

  std::string report() const override {
    std::ostringstream o;
    o << doneSteps_ << " steps on " << (device_ ? "OpenCL" : "C++ reference") << ", radius " << s_.radius;
    if (!figures_.empty())
      o << std::fixed << std::setprecision(2) << ", smoothness " << figures_.front() << "° -> " << figures_.back()
        << "° (ρ-weighted mean angle to " << std::setprecision(1)
        << (grid_.sortedIndex().empty() ? 0.0 : double(pairs_) / double(grid_.sortedIndex().size()))
        << " neighbours)";
    return o.str();
  }

  // "smoothness": the figure before the first step, then after every step.
  std::map<std::string, std::vector<double>> series() const override { return {{"smoothness", figures_}}; }

 private:
  SmoothFieldStepResult run(Swarm& swarm, RunContext& ctx, bool update) {
    if (device_) return device_->step(next_, &swarm.d2.values, update);
    return smoothFieldStepReference(s_, grid_, swarm.position, swarm.normal, rho_, swarm.d1.values, next_,
                                    ctx.threads, update);
  }

  bool stopHere() const {
    if (steps_ > 0) return doneSteps_ >= steps_;
    if (doneSteps_ >= maxSteps_) return true;
    // figures_[k] is the figure after k steps; the latest known improvement
    // is that of step k = size − 1 (one step behind: the figure after a step
    // comes with the next one).
    const size_t k = figures_.size();
    if (k < 2) return false;
    return figures_[k - 2] - figures_[k - 1] <= tolerance_ * figures_[k - 2];
  }

  int64_t steps_ = 20, maxSteps_ = 200, doneSteps_ = 0;
  double tolerance_ = 0.01, radius_ = 0.0, epsilon_ = 0.0, rhoFloor_ = 0.0;
  bool initialise_ = true, finished_ = false;
  std::string backendName_;
  Backend backend_ = Backend::Auto;
  SmoothFieldSettings s_;
  CellGrid grid_;
  std::unique_ptr<SmoothFieldDevice> device_;
  std::vector<float> rho_;
  std::vector<Vec3f> next_;
  std::vector<double> figures_;
  size_t pairs_ = 0;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(SmoothField, "SmoothField",
                      "smooths the cross-field d1/d2 from the principal directions k1/k2, weighted by ρ (5.3.2)");

}  // namespace vf
