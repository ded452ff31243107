#include "styles/suggestive_contours.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/parallel.h"
#include "particles/cell_grid.h"
#include "styles/contour_runs.h"
#include "styles/contour_visibility.h"
#include "styles/stroke_chains.h"
#include "styles/visualiser.h"
#include "volume/volume.h"

namespace vf {
namespace {

// Seeds: flies with a neighbour this close (spacings) on the other side of
// κr = 0, in the direction κr grows along w.
constexpr double kSeedBandSpacings = 1.5;
// The gradient of κr: central differences over this many voxels.
constexpr double kDifferenceVoxels = 0.25;
// Strokes shorter than this many trace steps (1.8 mm at the default step
// of 0.3 mm), once the runs are chained, are dropped: specks where a curve
// just grazes the thresholds, or the zeros of κr round a bump of noise a
// few voxels wide that the blur left, not lines.
constexpr double kMinStrokeSteps = 6.0;
// Points are moved from the blurred field's iso-surface onto the volume's
// own (its Catmull-Rom cubic, where the flies and the outlines lie) by at
// most this many voxels before they are tested and drawn.
constexpr double kMaxSnapVoxels = 2.0;

double quadratic(const Mat3d& m, const Vec3d& a) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += a[i] * m(i, j) * a[j];
  return s;
}

// p moved along the gradient onto f = iso of the cubic; p itself when
// Newton does not settle within the reach.
Vec3d snapToSurface(const CubicField& cubic, double iso, const Vec3d& p, double reach) {
  Vec3d x = p;
  for (int k = 0; k < 6; ++k) {
    const FieldDerivatives d = cubic.derivatives(x);
    const double gg = d.gradient.dot(d.gradient);
    if (!(gg > 0)) return p;
    const Vec3d dx = d.gradient * (-(d.value - iso) / gg);
    x += dx;
    if (!((x - p).length() <= reach)) return p;
    if (dx.length() < 1e-3 * reach) return x;
  }
  return x;
}

}  // namespace

RadialCurvature radialCurvature(const Camera& cam, const Vec3d& p, const FieldDerivatives& d) {
  RadialCurvature r;
  const double gl = d.gradient.length();
  if (!(gl > 0)) return r;
  r.valid = true;
  r.n = d.gradient * (-1.0 / gl);
  const Mat3d G = geometryTensor(d.gradient, d.hessian);
  const Vec3d e = cam.toEye(p);
  r.ne = r.n.dot(e);
  r.w = e - r.n * r.ne;
  const double ww = r.w.dot(r.w);
  r.kr = ww > 1e-12 ? quadratic(G, r.w) / ww : 0.5 * (G(0, 0) + G(1, 1) + G(2, 2));
  return r;
}

ContourCondition radialCurvatureCondition(const Camera& cam, ContourField field, double h) {
  ContourCondition c;
  c.value = [cam](const Vec3d& p, const FieldDerivatives& d) { return radialCurvature(cam, p, d).kr; };
  c.gradient = [cam, field, h](const Vec3d& p, const FieldDerivatives&) {
    Vec3d g(0.0);
    for (int k = 0; k < 3; ++k) {
      Vec3d a = p, b = p;
      a[k] += h;
      b[k] -= h;
      g[k] = (radialCurvature(cam, a, field(a)).kr - radialCurvature(cam, b, field(b)).kr) / (2.0 * h);
    }
    return g;
  };
  return c;
}

SuggestiveContourStats drawSuggestiveContours(const SwarmInView& in, const SuggestiveContourSettings& set,
                                              MarkList& out) {
  SuggestiveContourStats stats;
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  const int threads = resolveThreads(0);
  const double voxel = in.volume.meanVoxelInWindow();
  const double spacing = in.spacing > 0 ? in.spacing : voxel;
  const double pointsPerMm = 72.0 / 25.4;
  const double step = set.stepMm * pointsPerMm / cam.scale();
  const double cosMin = std::cos(set.minAngleDeg * M_PI / 180.0);

  auto blurred = std::make_shared<const CurvatureField>(in.session, in.volume, set.scale, threads);
  const ContourField field = [blurred](const Vec3d& p) { return blurred->derivatives(p); };
  const ContourCondition condition = radialCurvatureCondition(cam, field, kDifferenceVoxels * voxel);

  // κr at the flies the view shows (facing the eye, not face-on).
  std::vector<size_t> shown;
  forEachShownFly(in, true, 0.0, [&](const ShownFly& f) { shown.push_back(f.index); });
  std::vector<RadialCurvature> rc(shown.size());
  parallelFor(shown.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const Vec3d p(s.position[shown[k]]);
      rc[k] = radialCurvature(cam, p, field(p));
    }
  });
  // Seeds: a shown fly with κr < 0 whose neighbour along w has κr > 0, or
  // the other way round (the discrete DwKr > 0), nearest the zero first.
  std::vector<Vec3f> pos(shown.size());
  for (size_t k = 0; k < shown.size(); ++k) pos[k] = s.position[shown[k]];
  CellGrid grid;
  grid.build(pos, float(kSeedBandSpacings * spacing), threads);
  const double band2 = kSeedBandSpacings * kSeedBandSpacings * spacing * spacing;
  std::vector<uint8_t> isSeed(shown.size(), 0);
  parallelFor(shown.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const RadialCurvature& a = rc[k];
      if (!a.valid || !(a.ne > 0 && a.ne < cosMin)) continue;
      const Vec3f p = pos[k];
      bool found = false;
      grid.forEachNear(p, [&](uint32_t j, const Vec3f& q) {
        if (found || !rc[j].valid || (rc[j].kr > 0) == (a.kr > 0)) return;
        const Vec3f dq = q - p;
        if (double(dq.lengthSqr()) > band2) return;
        const double along = Vec3d(dq).dot(a.w);
        if ((rc[j].kr - a.kr) * along > 0) found = true;
      });
      isSeed[k] = found;
    }
  });
  std::vector<size_t> order;
  for (size_t k = 0; k < shown.size(); ++k)
    if (isSeed[k]) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return std::abs(rc[a].kr) < std::abs(rc[b].kr); });
  // In groups growing fourfold: a group's seeds near the curves the groups
  // before traced are dropped before they are projected (most of them, on
  // a long curve with many flies along it).
  std::vector<std::vector<Vec3d>> seeds;
  for (size_t k = 0, size = 256; k < order.size(); size *= 4) {
    seeds.emplace_back();
    for (size_t end = std::min(order.size(), k + size); k < end; ++k) seeds.back().emplace_back(pos[order[k]]);
  }
  stats.seeds = order.size();
  if (order.empty()) return stats;

  ContourTraceSettings ts;
  ts.iso = s.isoNormalised;
  ts.step = step;
  ts.seedReach = std::max(3.0 * spacing, 4.0 * step);
  ts.domain = in.domain;
  const ContourTracer tracer(in.volume, field, condition, ts);
  const std::vector<ContourCurve> curves = tracer.trace(seeds, threads);
  stats.curves = curves.size();

  // Facing, angle and strength per point, then the kept points moved onto
  // the swarm's surface and tested against the view.
  std::vector<Vec3d> all;
  for (const auto& c : curves) all.insert(all.end(), c.points.begin(), c.points.end());
  stats.points = all.size();
  std::vector<uint8_t> keep(all.size(), 0);
  const CubicField cubic(in.volume);
  std::vector<Vec3d> onSurface(all.size());
  parallelFor(all.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d& p = all[i];
      const FieldDerivatives d = field(p);
      const RadialCurvature r = radialCurvature(cam, p, d);
      const double wl = r.w.length();
      if (!r.valid || !(r.ne > 0 && r.ne < cosMin) || !(wl > 0)) continue;
      const double dw = condition.gradient(p, d).dot(r.w) / wl;  // DŵKr, 1/window²
      if (!(dw >= set.threshold)) continue;
      keep[i] = 1;
      onSurface[i] = snapToSurface(cubic, s.isoNormalised, p, kMaxSnapVoxels * voxel);
    }
  });
  std::vector<Vec3d> tested;
  std::vector<size_t> testedAt;
  for (size_t i = 0; i < all.size(); ++i)
    if (keep[i]) {
      tested.push_back(onSurface[i]);
      testedAt.push_back(i);
    }
  stats.kept = tested.size();
  ContourSight sight;
  sight.volume = &in.volume;
  sight.iso = s.isoNormalised;
  sight.camera = &cam;
  sight.depths = in.filtered() ? in.depths : nullptr;
  sight.slack = kBufferSlackSpacings * spacing;
  sight.domain = in.domain;
  sight.session = &in.session;
  sight.minJump = 0.0;
  for (const auto& o : in.occluders)
    if (!(o.volume == &in.volume && o.iso == s.isoNormalised)) sight.occluders.push_back({o.volume, o.iso, o.domain});
  const std::vector<uint8_t> seenTested = contourPointsSeen(tested, sight, threads);
  std::vector<uint8_t> seen(all.size(), 0);
  for (size_t k = 0; k < tested.size(); ++k) seen[testedAt[k]] = seenTested[k];

  for (uint8_t v : seen) stats.seenPoints += v;
  const std::vector<PagePolyline> runs = seenRuns(curves, seen, cam, &onSurface);
  const double stepPt = set.stepMm * pointsPerMm;
  for (const PagePolyline& pl : chainStrokes(runs, 0.25 * stepPt, 1.5 * stepPt)) {
    double length = 0.0;
    for (size_t k = 1; k < pl.points.size(); ++k)
      length += std::hypot(double(pl.points[k][0] - pl.points[k - 1][0]), double(pl.points[k][1] - pl.points[k - 1][1]));
    if (length < kMinStrokeSteps * stepPt) continue;
    stats.lengthPt += length;
    ++stats.strokes;
    out.stroke(pl.points, set.width, in.style.colour, pl.depth);
  }
  return stats;
}

}  // namespace vf
