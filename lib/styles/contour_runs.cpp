#include "styles/contour_runs.h"

namespace vf {

void closeSmallGaps(const std::vector<ContourCurve>& curves, size_t maxGap, std::vector<uint8_t>& seen) {
  size_t at = 0;
  for (const auto& c : curves) {
    const size_t n = c.points.size();
    for (size_t k = 1; k + 1 < n; ++k) {
      if (seen[at + k]) continue;
      size_t e = k;
      while (e < n && !seen[at + e]) ++e;
      if (e < n && e - k <= maxGap && seen[at + k - 1])
        for (size_t j = k; j < e; ++j) seen[at + j] = 1;
      k = e;
    }
    at += n;
  }
}

std::vector<PagePolyline> seenRuns(const std::vector<ContourCurve>& curves, const std::vector<uint8_t>& seen,
                                   const Camera& cam, const std::vector<Vec3d>* drawn) {
  std::vector<PagePolyline> runs;
  size_t at = 0;
  for (const auto& c : curves) {
    const size_t n = c.points.size();
    // A closed curve is walked from a point the view does not see, so a
    // run across its seam is one run; seen all round, it closes on itself.
    size_t first = 0;
    bool whole = c.closed;
    if (c.closed)
      for (size_t k = 0; k < n; ++k)
        if (!seen[at + k]) {
          first = k;
          whole = false;
          break;
        }
    PagePolyline cur;
    double depthSum = 0;
    auto flush = [&]() {
      if (cur.points.size() >= 2) {
        cur.depth = float(depthSum / double(cur.points.size()));
        runs.push_back(std::move(cur));
      }
      cur = PagePolyline{};
      depthSum = 0;
    };
    for (size_t m = 0; m < n + (whole ? 1 : 0); ++m) {
      const size_t k = (first + m) % n;
      if (!seen[at + k]) {
        flush();
        continue;
      }
      const auto q = cam.project(drawn ? (*drawn)[at + k] : c.points[k]);
      cur.points.push_back({float(q.x), float(q.y)});
      depthSum += q.depth;
    }
    flush();
    at += n;
  }
  return runs;
}

}  // namespace vf
