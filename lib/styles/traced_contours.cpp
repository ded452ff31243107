#include "styles/traced_contours.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <cstdio>
#include <cstdlib>

#include "core/parallel.h"
#include "particles/cell_grid.h"
#include "styles/contour_tracer.h"
#include "styles/contour_visibility.h"
#include "styles/stroke_chains.h"
#include "styles/visualiser.h"
#include "surface/curvature.h"
#include "volume/volume.h"

namespace vf {
namespace {

// The ID-buffer test forgives own-surface cones this many particle spacings
// in front of a contour point: near an outline the surface turns away, and
// the flies just inside it lie nearer the eye than the outline itself. The
// trilinear walk, not the buffer, decides for occluders this close.
constexpr double kBufferSlackSpacings = 3.0;
// Seeds: flies within this many spacings of a fly on the other side of the
// contour (n·e of the other sign), so only the band along the contour is
// projected, not every grazing fly of a large flat face.
constexpr double kSeedBandSpacings = 1.5;

}  // namespace

TracedContourStats drawTracedContours(const SwarmInView& in, const TracedContourSettings& set, MarkList& out) {
  TracedContourStats stats;
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  const int threads = resolveThreads(0);
  const double spacing = in.spacing > 0 ? in.spacing : in.volume.meanVoxelInWindow();
  const double pointsPerMm = 72.0 / 25.4;
  const double step = set.stepMm * pointsPerMm / cam.scale();

  // Seeds: shown flies facing the eye near the contour, nearest it first.
  std::vector<double> ne(s.size());
  for (size_t i = 0; i < s.size(); ++i) ne[i] = Vec3d(s.normal[i]).dot(cam.toEye(Vec3d(s.position[i])));
  CellGrid grid;
  grid.build(s.position, float(kSeedBandSpacings * spacing), threads);
  const double band2 = kSeedBandSpacings * kSeedBandSpacings * spacing * spacing;
  const double tauMax = set.threshold * spacing;
  std::vector<size_t> candidates;
  forEachShownFly(in, true, 0.0, [&](const ShownFly& f) {
    const Vec3d e = cam.toEye(f.position);
    const double n = f.normal.dot(e);
    if (set.constantWidth) {
      const double a = s.kappa1[f.index] * Vec3d(s.k1[f.index]).dot(e), b = s.kappa2[f.index] * Vec3d(s.k2[f.index]).dot(e);
      const double den = std::sqrt(a * a + b * b);
      if (!(den > 0 && n / den < tauMax)) return;
    } else if (!(n < set.threshold)) {
      return;
    }
    candidates.push_back(f.index);
  });
  if (std::getenv("VF_ALLSEEDS")) {
    std::vector<uint8_t> isShown(s.size(), 0);
    for (size_t i : candidates) isShown[i] = 1;
    for (size_t i = 0; i < s.size(); ++i)
      if (!isShown[i] && (std::getenv("VF_ANYNE") || std::abs(ne[i]) < set.threshold) && cam.project(Vec3d(s.position[i])).inFront) candidates.push_back(i);
  }
  std::vector<uint8_t> inBand(candidates.size(), 0);
  parallelFor(candidates.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const Vec3f p = s.position[candidates[k]];
      const bool facing = ne[candidates[k]] > 0.0;
      bool found = false;
      grid.forEachNear(p, [&](uint32_t j, const Vec3f& q) {
        if (!found && (ne[j] > 0.0) != facing && double((q - p).lengthSqr()) <= band2) found = true;
      });
      inBand[k] = found;
    }
  });
  std::vector<size_t> seedFlies;
  for (size_t k = 0; k < candidates.size(); ++k)
    if (inBand[k] || std::getenv("VF_NOBAND")) seedFlies.push_back(candidates[k]);
  std::stable_sort(seedFlies.begin(), seedFlies.end(), [&](size_t a, size_t b) { return std::abs(ne[a]) < std::abs(ne[b]); });
  std::vector<Vec3d> seeds;
  for (size_t i : seedFlies) seeds.emplace_back(s.position[i]);
  stats.seeds = seeds.size();
  if (seeds.empty()) return stats;

  ContourField field;
  std::shared_ptr<const CurvatureField> blurred;
  std::shared_ptr<const CubicField> cubic;
  if (set.fieldScale > 0) {
    blurred = std::make_shared<const CurvatureField>(in.session, in.volume, set.fieldScale, threads);
    field = [blurred](const Vec3d& p) { return blurred->derivatives(p); };
  } else {
    cubic = std::make_shared<const CubicField>(in.volume);
    field = [cubic](const Vec3d& p) { return cubic->derivatives(p); };
  }
  ContourTraceSettings ts;
  ts.iso = s.isoNormalised;
  ts.step = step;
  ts.seedReach = std::max(3.0 * spacing, 4.0 * step);
  ts.domain = in.domain;
  const ContourTracer tracer(in.volume, field, silhouetteCondition(cam), ts);
  const std::vector<ContourCurve> curves = tracer.trace(seeds, threads);
  stats.curves = curves.size();

  std::vector<Vec3d> all;
  for (const auto& c : curves) all.insert(all.end(), c.points.begin(), c.points.end());
  stats.points = all.size();
  ContourSight sight;
  sight.volume = &in.volume;
  sight.iso = s.isoNormalised;
  sight.camera = &cam;
  sight.depths = in.filtered() ? in.depths : nullptr;
  sight.slack = kBufferSlackSpacings * spacing;
  sight.domain = in.domain;
  sight.session = &in.session;
  sight.minJump = set.minJumpMm * pointsPerMm / cam.scale();
  const std::vector<uint8_t> seen = contourPointsSeen(all, sight, threads);

  // The runs the view sees, as page polylines.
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
      if (m < n) ++stats.seenPoints;
      const auto q = cam.project(c.points[k]);
      cur.points.push_back({float(q.x), float(q.y)});
      depthSum += q.depth;
    }
    flush();
    at += n;
  }
  // Curves are apart by construction; chaining joins the runs that meet end
  // to end (where a trace stopped on meeting another).
  const double stepPt = set.stepMm * pointsPerMm;
  for (const PagePolyline& pl : chainStrokes(runs, 0.25 * stepPt, 1.5 * stepPt))
    out.stroke(pl.points, set.width, in.style.colour, pl.depth);
  if (std::getenv("VF_CONTOUR_DEBUG"))
    std::fprintf(stderr, "traced contours: %zu candidates, %zu seeds, %zu curves, %zu points, %zu seen\n", candidates.size(),
                 stats.seeds, stats.curves, stats.points, stats.seenPoints);
  return stats;
}

}  // namespace vf
