#include "styles/traced_contours.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/parallel.h"
#include "styles/contour_runs.h"
#include "styles/contour_seeds.h"
#include "styles/contour_tracer.h"
#include "styles/contour_visibility.h"
#include "styles/stroke_chains.h"
#include "styles/visualiser.h"
#include "surface/curvature.h"
#include "surface/gradient_field.h"
#include "volume/volume.h"

namespace vf {
namespace {

// Hidden gaps of at most this many points between seen ones are closed
// (styles/contour_runs.h).
constexpr size_t kMaxClosedGap = 2;
// Traced points move onto the trilinear surface's contour within this many
// voxels, or stay where the trace put them.
constexpr double kRefineReachVoxels = 0.5;
constexpr double kRefineToleranceVoxels = 1e-2;

// The shown flies facing the eye nearest the contour (n·e below the
// threshold, or τ with constant width), nearest first.
std::vector<Vec3d> flySeeds(const SwarmInView& in, const TracedContourSettings& set, double spacing) {
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  std::vector<double> ne(s.size());
  for (size_t i = 0; i < s.size(); ++i) ne[i] = Vec3d(s.normal[i]).dot(cam.toEye(Vec3d(s.position[i])));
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
  std::vector<size_t> chosen = candidates;
  std::stable_sort(chosen.begin(), chosen.end(), [&](size_t a, size_t b) { return ne[a] < ne[b]; });
  std::vector<Vec3d> seeds;
  for (size_t i : chosen) seeds.emplace_back(s.position[i]);
  return seeds;
}

// The field a trace runs on (kept alive by the returned function).
ContourField tracedField(const SwarmInView& in, double scale, int threads) {
  if (scale > 0) {
    auto blurred = std::make_shared<const CurvatureField>(in.session, in.volume, scale, threads);
    return [blurred](const Vec3d& p) { return blurred->derivatives(p); };
  }
  auto cubic = std::make_shared<const CubicField>(in.volume);
  return [cubic](const Vec3d& p) { return cubic->derivatives(p); };
}

}  // namespace

TracedContourStats drawTracedContours(const SwarmInView& in, const TracedContourSettings& set, MarkList& out) {
  TracedContourStats stats;
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  const int threads = resolveThreads(0);
  const double spacing = in.spacing > 0 ? in.spacing : in.volume.meanVoxelInWindow();
  const double voxel = in.volume.meanVoxelInWindow();
  const double pointsPerMm = 72.0 / 25.4;
  const double step = set.stepMm * pointsPerMm / cam.scale();
  const IdBuffer* depths = in.filtered() ? in.depths : nullptr;
  const double slack = kBufferSlackSpacings * spacing;

  // The flies in groups of growing size, nearest the contour first: a
  // group's seeds within a step of the curves the groups before traced are
  // dropped before they are projected, so most of a long contour's flies
  // cost nothing.
  std::vector<std::vector<Vec3d>> seeds;
  {
    const std::vector<Vec3d> flies = flySeeds(in, set, spacing);
    for (size_t k = 0, size = 256; k < flies.size(); size *= 4) {
      const size_t end = std::min(flies.size(), k + size);
      seeds.emplace_back(flies.begin() + long(k), flies.begin() + long(end));
      k = end;
    }
  }
  seeds.emplace_back();
  if (set.seedCells) {
    // After the flies, the cells the contour crosses, but for those the ID
    // buffer already shows hidden: a speck too small for the lattice still
    // gets its outline, and no hidden contour is traced for nothing.
    const auto cells = surfaceCells(in.session, in.volume, s.isoNormalised, threads);
    for (const Vec3d& p : contourCells(in.volume, *cells, cam, in.domain, threads))
      if (!depths || depthsShow(*depths, cam, p, slack)) seeds.back().push_back(p);
  }
  for (const auto& g : seeds) stats.seeds += g.size();
  if (stats.seeds == 0) return stats;

  ContourTraceSettings ts;
  ts.iso = s.isoNormalised;
  ts.step = step;
  ts.seedReach = std::max(3.0 * spacing, 4.0 * step);
  ts.domain = in.domain;
  if (depths) ts.maySee = [depths, &cam, slack](const Vec3d& p) { return depthsShow(*depths, cam, p, slack); };
  const ContourTracer tracer(in.volume, tracedField(in, set.fieldScale, threads), silhouetteCondition(cam), ts);
  std::vector<ContourCurve> curves = tracer.trace(seeds, threads);
  stats.curves = curves.size();

  // The smooth field carries the trace; the outline is drawn where the
  // surface the flies sit on has it: each point moved onto the contour of
  // the trilinear field (surface/gradient_field.h), which is also where the
  // visibility walk and the ray-cast mesh have it.
  std::vector<Vec3d> all;
  for (const auto& c : curves) all.insert(all.end(), c.points.begin(), c.points.end());
  stats.points = all.size();
  {
    const GradientField lin(in.volume);
    ContourTraceSettings ls = ts;
    ls.seedReach = kRefineReachVoxels * voxel;
    ls.tolerance = kRefineToleranceVoxels;
    ls.iterations = 20;
    const ContourTracer refine(in.volume, [&lin](const Vec3d& p) { return lin.derivatives(p); }, silhouetteCondition(cam), ls);
    parallelFor(all.size(), threads, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) {
        Vec3d q;
        if (refine.project(all[k], q)) all[k] = q;
      }
    });
  }
  ContourSight sight;
  sight.volume = &in.volume;
  sight.iso = s.isoNormalised;
  sight.camera = &cam;
  sight.depths = depths;
  sight.slack = slack;
  sight.domain = in.domain;
  sight.session = &in.session;
  sight.minJump = set.minJumpMm * pointsPerMm / cam.scale();
  // The swarm's own surface (a copy of it in the group, say) is the own walk's.
  for (const auto& o : in.occluders)
    if (!(o.volume == &in.volume && o.iso == s.isoNormalised)) sight.occluders.push_back({o.volume, o.iso, o.domain});
  std::vector<uint8_t> seen = contourPointsSeen(all, sight, threads);
  closeSmallGaps(curves, kMaxClosedGap, seen);
  for (uint8_t v : seen) stats.seenPoints += v;

  // Curves are apart by construction; chaining joins the runs that meet end
  // to end (where a trace stopped on meeting another).
  const double stepPt = set.stepMm * pointsPerMm;
  const double minLength = set.minLengthMm * pointsPerMm;
  for (const PagePolyline& pl : chainStrokes(seenRuns(curves, seen, cam, &all), 0.25 * stepPt, 1.5 * stepPt)) {
    if (minLength > 0) {
      double length = 0;
      for (size_t k = 1; k < pl.points.size(); ++k)
        length += std::hypot(double(pl.points[k][0] - pl.points[k - 1][0]), double(pl.points[k][1] - pl.points[k - 1][1]));
      if (length < minLength) continue;
    }
    out.stroke(pl.points, set.width, in.style.colour, pl.depth);
  }
  return stats;
}

}  // namespace vf
