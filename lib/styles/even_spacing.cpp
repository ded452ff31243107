#include "styles/even_spacing.h"

#include <cmath>
#include <limits>

#include "particles/cell_grid.h"

namespace vf {

bool EvenSpacing::near(const Vec3d& p, double distance) const {
  const int64_t cx = int64_t(std::floor(p.x() / cell_)), cy = int64_t(std::floor(p.y() / cell_)),
                cz = int64_t(std::floor(p.z() / cell_));
  const double d2 = distance * distance;
  for (int64_t z = cz - 1; z <= cz + 1; ++z)
    for (int64_t y = cy - 1; y <= cy + 1; ++y)
      for (int64_t x = cx - 1; x <= cx + 1; ++x) {
        const auto it = grid_.find(key(x, y, z));
        if (it == grid_.end()) continue;
        for (const auto& q : it->second) {
          // Hash collisions only add candidates; the distance decides.
          if ((q - p).lengthSqr() < d2) return true;
        }
      }
  return false;
}

bool EvenSpacing::accept(HatchTracer::Hatch& h) {
  if (h.points.empty() || near(h.points[h.start], spacing_)) {
    h.points.clear();
    h.segmentFly.clear();
    return false;
  }
  size_t lo = h.start, hi = h.start;
  while (lo > 0 && !near(h.points[lo - 1], 0.5 * spacing_)) --lo;
  while (hi + 1 < h.points.size() && !near(h.points[hi + 1], 0.5 * spacing_)) ++hi;
  if (hi == lo) {
    h.points.clear();
    h.segmentFly.clear();
    return false;
  }
  std::vector<Vec3d> pts(h.points.begin() + long(lo), h.points.begin() + long(hi) + 1);
  std::vector<int32_t> flies(h.segmentFly.begin() + long(lo), h.segmentFly.begin() + long(hi));
  h.points = std::move(pts);
  h.segmentFly = std::move(flies);
  h.start -= lo;
  for (const auto& p : h.points)
    grid_[key(int64_t(std::floor(p.x() / cell_)), int64_t(std::floor(p.y() / cell_)), int64_t(std::floor(p.z() / cell_)))]
        .push_back(p);
  return true;
}

std::array<double, 2> hatchSeparation(const std::vector<HatchTracer::Hatch>& hatches, double reach) {
  std::vector<Vec3f> pts;
  std::vector<uint32_t> owner;
  for (size_t k = 0; k < hatches.size(); ++k)
    for (const auto& p : hatches[k].points) {
      pts.push_back(Vec3f(float(p.x()), float(p.y()), float(p.z())));
      owner.push_back(uint32_t(k));
    }
  if (pts.empty()) return {0, 0};
  const float cell = float(reach);
  CellGrid grid;
  grid.build(pts, cell, 1);
  double sum = 0, sum2 = 0;
  size_t m = 0;
  for (size_t k = 0; k < hatches.size(); ++k) {
    if (hatches[k].points.empty()) continue;
    const Vec3d& c = hatches[k].points[hatches[k].start];
    const Vec3f cf(float(c.x()), float(c.y()), float(c.z()));
    float best = cell;
    grid.forEachNear(cf, [&](uint32_t j, const Vec3f& q) {
      if (owner[j] != k) best = std::min(best, (q - cf).length());
    });
    sum += best;
    sum2 += double(best) * best;
    ++m;
  }
  const double mean = sum / double(m), var = std::max(0.0, sum2 / double(m) - mean * mean);
  return {mean, mean > 0 ? std::sqrt(var) / mean : 0.0};
}

}  // namespace vf
