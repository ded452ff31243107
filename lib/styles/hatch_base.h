// What Hatch and HatchDensity share (thesis 5.3, A.1.3 VHatch): reading the
// hatch parameters, choosing the flies to hatch, tracing their hatches over
// the surface (styles/hatch_tracer.h) in parallel, and drawing each hatch
// as polylines of the segments whose nearest fly this view shows. The two
// differ only in how many hatches a fly gets for its light.
#pragma once
#include "styles/hatch_tracer.h"
#include "styles/mark_size.h"
#include "styles/visualiser.h"

namespace vf {

class HatchBase : public Visualiser {
 public:
  HatchBase(Params& p, const BuildContext& c);
  void draw(const SwarmInView& in, MarkList& out) const override;
  std::string fewMarksHint() const override {
    return "hatches stop where the surface turns by more than 'max_turn' or leaves the data, and 'spacing' drops close ones: on a surface too smooth or small for 'segments' x 'length', lower 'spacing' or raise 'max_turn'";
  }
  std::vector<FieldNeed> needs() const override {
    if (!worldDirection_.empty()) return {};
    std::vector<FieldNeed> n = {{"d1", "hatching along the field"}, {"d2", "hatching along the field"}};
    if (settings_.fallback.kind != HatchSettings::Fallback::Kind::None) n.push_back({"rho", "hatching with a fallback direction"});
    return n;
  }

 protected:
  // 0, 1 or 2 hatches for fly i lit L (2 only when cross-hatching).
  virtual int hatchesFor(const SwarmInView& in, size_t fly, double light) const = 0;
  bool cross_ = false;

 private:
  HatchSettings settings_;
  std::vector<double> worldDirection_;  // empty: the field
  std::vector<double> fallbackDirection_;  // patient axes; empty: none or the view's up
  MarkSize width_;
  bool cull_ = true;
  double spacing_ = 0.0;
};

}  // namespace vf
