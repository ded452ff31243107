// DistributeLinks (thesis 5.3.3, figure 5.18, A.1.2 BDistributeLinks, B.1.1):
// moves linked flies by the weighted sum of five rules — separation (the
// DistributeFloaters repulsion), line straightening, field alignment, fold
// prevention and segment-length preservation — in the tangent plane, then
// back onto the iso-surface as DistributeFloaters does. Parameters as
// DistributeFloaters' (iso, steps, max_step, sigma, rate, ...), plus one
// weight per rule. C++ only: static chunks over a double buffer, so the
// result does not depend on the thread count. Needs LinkHatches first.
#include <cmath>
#include <sstream>
#include <utility>

#include "behaviours/behaviour.h"
#include "behaviours/surface_following.h"
#include "behaviours/link_direction.h"
#include "surface/hatch_links.h"
#include "particles/cell_grid.h"
#include "volume/volume.h"

namespace vf {
namespace {

class DistributeLinks : public Behaviour {
 public:
  DistributeLinks(Params& p, const BuildContext& c) {
    common_.read(p, c);
    direction_.read(p, c, "direction for the alignment rule: \"field\" (d1/d2, needs SmoothField) or a fixed "
                          "direction in patient axes; use the one LinkHatches used");
    sigma_ = p.getDouble("sigma", 0.0, "separation radius σ; 0 = √3·Δx of the locating step, as DistributeFloaters");
    steps_ = p.getInt("steps", 25, 1, 100000, "steps to run");
    s_.rate = p.getDouble("rate", 0.5, "separation: gain on the diagonal Newton step, as DistributeFloaters");
    s_.stiffnessFloor = p.getDouble("stiffness_floor", 0.5, "separation: pair distance (fraction of σ) below which "
                                                            "the Newton step stops shrinking");
    maxStepFraction_ = p.getDouble("max_step", 0.0, "longest move per step, window units; 0 = 0.25·σ");
    s_.sameSideOnly = p.getBool("same_side_only", false, "separation ignores neighbours whose normal faces away");
    s_.separation = p.getDouble("separation", 1.0, "weight of rule 1, separation (the floaters' repulsion)");
    s_.straightening = p.getDouble("straightening", 0.5, "weight of rule 2, ½(prev + next) − p");
    s_.alignment = p.getDouble("alignment", 0.25, "weight of rule 3, d_prev|r| − r towards the field line of prev");
    s_.folding = p.getDouble("folding", 0.25, "weight of rule 4, fold prevention r_ij − r_jk");
    s_.length = p.getDouble("length", 0.25, "weight of rule 5, (|r| − σ′) r/|r| per linked neighbour");
    targetLength_ = p.getDouble("target_length", 0.0, "σ′, the link length rule 5 keeps, window units; "
                                                      "0 = the mean link length when the behaviour starts");
    if (c.documenting) return;
    if (sigma_ < 0) p.fail("sigma", "'sigma' must be positive (or 0 for the default)");
    if (steps_ <= 0) p.fail("steps", "'steps' must be positive");
    if (!(s_.rate > 0)) p.fail("rate", "'rate' must be positive");
    if (!(s_.stiffnessFloor > 0 && s_.stiffnessFloor < 1)) p.fail("stiffness_floor", "'stiffness_floor' must be in (0, 1)");
    if (maxStepFraction_ < 0) p.fail("max_step", "'max_step' must not be negative");
    if (targetLength_ < 0) p.fail("target_length", "'target_length' must not be negative");
    const std::pair<const char*, double> weights[] = {{"separation", s_.separation}, {"straightening", s_.straightening},
                                                      {"alignment", s_.alignment}, {"folding", s_.folding},
                                                      {"length", s_.length}};
    for (const auto& [k, w] : weights)
      if (!(w >= 0)) p.fail(k, std::string("'") + k + "' must not be negative");
  }

  void prepare(const Volume& v, const ResourceLimits&) override { common_.prepare(v); }

  std::vector<FieldNeed> needs() const override {
    std::vector<FieldNeed> n{{"link", "DistributeLinks"}};
    if (direction_.field && s_.alignment != 0.0) n.push_back({"d1", "DistributeLinks with direction = \"field\""});
    return n;
  }

  void init(Swarm& swarm, RunContext& ctx) override {
    swarm.require("link", "DistributeLinks");
    if (direction_.field && s_.alignment != 0.0) swarm.require("d1", "DistributeLinks with direction = \"field\"");
    s_.direction = direction_.resolve(ctx.volume);
    s_.iso = common_.isoFor(swarm);
    s_.damping = common_.damping;
    s_.reprojections = common_.reprojections;
    double sigma = sigma_;
    if (sigma == 0.0) {
      const double dx = swarm.locationStep > 0 ? swarm.locationStep : 2.0 * ctx.volume.meanVoxelInWindow();
      sigma = std::sqrt(3.0) * dx;
    }
    s_.sigma = sigma;
    s_.maxStep = maxStepFraction_ > 0 ? maxStepFraction_ : 0.25 * sigma;
    before_ = measure(swarm);
    s_.targetLength = targetLength_ > 0 ? targetLength_ : before_.meanLinkLength;
    doneSteps_ = 0;
    motion_.clear();
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    grid_.build(swarm.position, float(s_.sigma), ctx.threads);
    const bool field = s_.direction.useField && swarm.d1.filled();
    const auto r = linking::distributeLinksStep(s_, ctx.volume, grid_, swarm.position, swarm.normal,
                                                field ? &swarm.d1.values : nullptr,
                                                field && swarm.d2.filled() ? &swarm.d2.values : nullptr,
                                                swarm.link.values, next_, nextNormal_, ctx.threads);
    swarm.position.swap(next_);
    swarm.normal.swap(nextNormal_);
    motion_.push_back(r.meanMotion);
    ++doneSteps_;
    if (done()) after_ = measure(swarm);
  }

  bool movesAlongSurface() const override { return true; }
  bool done() const override { return doneSteps_ >= steps_; }
  double fractionDone() const override { return double(doneSteps_) / double(steps_); }

  std::string report() const override {
    std::ostringstream o;
    o << doneSteps_ << " steps, σ=" << s_.sigma << ", σ′=" << s_.targetLength << "; link angle to the preferred "
      << "direction " << before_.meanAngle << "° -> " << after_.meanAngle << "°, link length " << before_.meanLinkLength
      << " -> " << after_.meanLinkLength;
    return o.str();
  }

  std::map<std::string, std::vector<double>> series() const override { return {{"motion", motion_}}; }

 private:
  linking::LinkStats measure(const Swarm& swarm) const {
    const bool field = s_.direction.useField && swarm.d1.filled();
    return linking::measureLinks(s_.direction, swarm.position, swarm.normal, field ? &swarm.d1.values : nullptr,
                                 field && swarm.d2.filled() ? &swarm.d2.values : nullptr, swarm.link.values);
  }

  SurfaceFollowing common_;
  linking::DirectionParam direction_;
  linking::DistributeLinksSettings s_;
  double sigma_ = 0, maxStepFraction_ = 0, targetLength_ = 0;
  int64_t steps_ = 25, doneSteps_ = 0;
  linking::LinkStats before_, after_;
  CellGrid grid_;
  std::vector<Vec3f> next_, nextNormal_;
  std::vector<double> motion_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(DistributeLinks, "DistributeLinks",
                      "moves linked flies by the five rules of figure 5.18: separation, straightening, field "
                      "alignment, fold prevention, length preservation (5.3.3)");

}  // namespace vf
