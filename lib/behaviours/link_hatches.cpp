// LinkHatches (thesis 5.3.3, A.1.2 BLinkHatches, B.1.1): chains the flies
// into hatches along a preferred direction (a fixed patient direction, or
// the smoothed cross-field d1/d2 of SmoothField), with the error correction
// of eqs. 5.15–5.16, and fills the swarm's `link` field with each fly's
// {prev, next}. One step; the flies do not move. The algorithm is
// lib/surface/hatch_links.h; draw the result with the Links visualiser.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "behaviours/behaviour.h"
#include "behaviours/link_direction.h"
#include "surface/hatch_links.h"
#include "particles/cell_grid.h"
#include "particles/swarm_stats.h"
#include "volume/volume.h"

namespace vf {
namespace {

class LinkHatches : public Behaviour {
 public:
  LinkHatches(Params& p, const BuildContext& c) {
    direction_.read(p, c, "preferred direction: \"field\" = the smoothed cross-field d1/d2 (needs SmoothField), "
                          "or a fixed direction in patient axes (x left, y posterior, z superior) projected on each "
                          "fly's tangent plane");
    s_.minLength = int(p.getInt("min_length", 3, 1, 10000, "hatches with fewer links are dissolved (B.1.1)"));
    s_.maxLength = int(p.getInt("max_length", 20, 1, 10000, "a hatch stops growing at this many links (B.1.1)"));
    radius_ = p.getDouble("radius", 0.0, "neighbour radius, window units; 0 = 1.6 particle spacings (the "
                                         "immediate neighbours of an even distribution, not the second ring at √3)");
    s_.maxAngle = p.getDouble("max_angle", 45.0, "degrees: a link may deviate at most this far from the "
                                                 "(corrected) preferred direction");
    correction_ = p.getString("error_correction", "compensate",
                              "eqs. 5.15-5.16: \"compensate\" (the next link leans against the last one's "
                              "error, accumulated), \"literal\" (the signs as printed, which repeat the error) "
                              "or \"off\"");
    s_.maxError = p.getDouble("max_error", 1.0, "the accumulated error of eq. 5.15 is kept at most this long "
                                                "(unit directions), so a blocked hatch does not turn round");
    s_.sameSideOnly = p.getBool("same_side_only", true, "never link flies whose normals face apart");
    order_ = p.getString("order", "random", "seed order: \"random\" (by the flies' random values) or \"index\"");
    if (c.documenting) return;
    if (s_.minLength < 1) p.fail("min_length", "'min_length' must be at least 1");
    if (s_.maxLength < s_.minLength) p.fail("max_length", "'max_length' must be at least min_length");
    if (!(radius_ >= 0 && radius_ < 1)) p.fail("radius", "'radius' must be in [0, 1) window units");
    if (!(s_.maxAngle > 0 && s_.maxAngle <= 90)) p.fail("max_angle", "'max_angle' must be in (0, 90] degrees");
    if (!(s_.maxError > 0)) p.fail("max_error", "'max_error' must be positive");
    if (correction_ == "compensate") s_.errorCorrection = linking::ErrorCorrection::Compensate;
    else if (correction_ == "literal") s_.errorCorrection = linking::ErrorCorrection::Literal;
    else if (correction_ == "off") s_.errorCorrection = linking::ErrorCorrection::Off;
    else p.fail("error_correction", "'error_correction' must be \"compensate\", \"literal\" or \"off\"");
    if (order_ != "random" && order_ != "index") p.fail("order", "'order' must be \"random\" or \"index\"");
  }

  std::vector<FieldNeed> needs() const override {
    if (direction_.field) return {{"d1", "LinkHatches with direction = \"field\""}};
    return {};
  }
  std::vector<std::string> fills() const override { return {"link"}; }

  void init(Swarm& swarm, RunContext& ctx) override {
    done_ = false;
    s_.direction = direction_.resolve(ctx.volume);
    if (direction_.field) swarm.require("d1", "LinkHatches with direction = \"field\"");
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    const size_t n = swarm.size();
    swarm.fill(swarm.link, LinkPair{-1, -1});
    done_ = true;
    if (n < 2) return;
    spacing_ = particleSpacing(swarm, ctx.threads);
    s_.radius = radius_ > 0 ? radius_ : 1.6 * spacing_;
    if (!(s_.radius > 0)) return;
    grid_.build(swarm.position, float(s_.radius), ctx.threads);
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    if (order_ == "random")
      std::stable_sort(order.begin(), order.end(),
                       [&](uint32_t a, uint32_t b) { return swarm.random[a] < swarm.random[b]; });
    const bool field = s_.direction.useField;
    stats_ = linking::linkHatches(s_, swarm.position, swarm.normal, field ? &swarm.d1.values : nullptr,
                                  field && swarm.d2.filled() ? &swarm.d2.values : nullptr, grid_, order,
                                  swarm.link.values);
  }

  bool done() const override { return done_; }

  std::string report() const override {
    std::ostringstream o;
    o << stats_.hatches << " hatches, mean " << stats_.meanLinks << " links (" << stats_.linkedFlies
      << " flies linked), link length " << stats_.meanLinkLength << ", " << stats_.meanAngle
      << "° from the preferred direction, radius " << s_.radius;
    return o.str();
  }

 private:
  linking::DirectionParam direction_;
  linking::LinkSettings s_;
  double radius_ = 0.0, spacing_ = 0.0;
  std::string order_, correction_;
  bool done_ = false;
  CellGrid grid_;
  linking::LinkStats stats_;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(LinkHatches, "LinkHatches",
                      "links the flies into hatches along a preferred direction or the field, with error "
                      "correction (5.3.3)");

}  // namespace vf
