// Evenly spaced hatches, the thesis's future work for hatching (5.3.3, 7):
// seed traced hatches at a fixed distance from the ones already drawn, using
// the flies as the store of nearby hatches. Hatches are taken in a fixed
// order; one whose fly lies closer than `spacing` to an accepted hatch of the
// same family (first or second direction) is dropped, and an accepted one is
// cut where it comes within half the spacing of another — the rule of
// Jobard and Lefer's evenly spaced streamlines, on the surface.
#pragma once
#include <unordered_map>
#include <vector>

#include "styles/hatch_tracer.h"

namespace vf {

class EvenSpacing {
 public:
  explicit EvenSpacing(double spacing) : spacing_(spacing), cell_(spacing) {}
  // Trims `h` in place against the accepted hatches and accepts what is
  // left; false (and `h` emptied) when nothing is left.
  bool accept(HatchTracer::Hatch& h);

 private:
  bool near(const Vec3d& p, double distance) const;
  int64_t key(int64_t x, int64_t y, int64_t z) const { return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791); }
  double spacing_, cell_;
  std::unordered_map<int64_t, std::vector<Vec3d>> grid_;
};

// For checking: per hatch, the distance from its fly to the nearest point of
// any other hatch, up to `reach` (window units; farther counts as reach);
// returns {mean, coefficient of variation}.
std::array<double, 2> hatchSeparation(const std::vector<HatchTracer::Hatch>& hatches, double reach);

}  // namespace vf
