#include "styles/contour_tracer.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/parallel.h"
#include "particles/domain.h"
#include "volume/volume.h"

namespace vf {

ContourCondition silhouetteCondition(const Camera& cam) {
  if (!cam.perspective()) {
    const Vec3d e = cam.toEye(cam.target());
    return {[e](const Vec3d&, const FieldDerivatives& d) { return d.gradient.dot(e); },
            [e](const Vec3d&, const FieldDerivatives& d) { return d.hessian * e; }};
  }
  const Vec3d eye = cam.eye();
  return {[eye](const Vec3d& p, const FieldDerivatives& d) { return d.gradient.dot(eye - p); },
          [eye](const Vec3d& p, const FieldDerivatives& d) { return d.hessian * (eye - p) - d.gradient; }};
}

// Traced points binned by cells one step wide: "does a curve pass here".
struct ContourTracer::Grid {
  struct Entry {
    Vec3d p;
    uint32_t curve;
    uint32_t serial;
  };
  double cell;
  std::unordered_map<int64_t, std::vector<Entry>> bins;
  uint32_t serial = 0;

  int64_t key(int x, int y, int z) const {
    return (int64_t(x) & 0x1fffff) | ((int64_t(y) & 0x1fffff) << 21) | ((int64_t(z) & 0x1fffff) << 42);
  }
  void add(const Vec3d& p, uint32_t curve) {
    bins[key(int(std::floor(p[0] / cell)), int(std::floor(p[1] / cell)), int(std::floor(p[2] / cell)))].push_back(
        {p, curve, serial++});
  }
  // Calls f(entry) for the entries within r (r ≤ 2 cells) of p until f returns true.
  template <class F>
  bool any(const Vec3d& p, double r, F&& f) const {
    const int cx = int(std::floor(p[0] / cell)), cy = int(std::floor(p[1] / cell)), cz = int(std::floor(p[2] / cell));
    const int reach = int(std::ceil(r / cell));
    for (int z = cz - reach; z <= cz + reach; ++z)
      for (int y = cy - reach; y <= cy + reach; ++y)
        for (int x = cx - reach; x <= cx + reach; ++x) {
          const auto it = bins.find(key(x, y, z));
          if (it == bins.end()) continue;
          for (const Entry& e : it->second)
            if ((e.p - p).lengthSqr() <= r * r && f(e)) return true;
        }
    return false;
  }
};

ContourTracer::ContourTracer(const Volume& volume, ContourField field, ContourCondition condition,
                             const ContourTraceSettings& s)
    : volume_(volume), field_(std::move(field)), c_(std::move(condition)), s_(s), voxel_(volume.meanVoxelInWindow()) {
  if (!(s_.seedReach > 0)) s_.seedReach = 4.0 * s_.step;
}

bool ContourTracer::inside(const Vec3d& p) const {
  const Vec3d& e = volume_.windowExtent();
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= 0.0 && p[k] <= e[k])) return false;
  return !s_.domain || s_.domain->contains(p);
}

bool ContourTracer::correct(const Vec3d& p, double reach, int iterations, Vec3d& out) const {
  Vec3d x = p;
  const double done = s_.tolerance * voxel_;
  for (int k = 0; k < iterations; ++k) {
    const FieldDerivatives d = field_(x);
    const Vec3d& a = d.gradient;
    const Vec3d b = c_.gradient(x, d);
    const double f1 = d.value - s_.iso, f2 = c_.value(x, d);
    const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b);
    const double det = aa * bb - ab * ab;
    // ∇f ∥ ∇c (or either zero): the two conditions meet in no curve here.
    if (!(det > 1e-10 * aa * bb) || !(aa > 0)) return false;
    const double l1 = (bb * f1 - ab * f2) / det, l2 = (aa * f2 - ab * f1) / det;
    const Vec3d dx = -(a * l1 + b * l2);
    x += dx;
    if (!((x - p).length() <= reach)) return false;
    if (dx.length() < done) {
      out = x;
      return inside(x);
    }
  }
  return false;
}

bool ContourTracer::project(const Vec3d& p, Vec3d& out) const { return correct(p, s_.seedReach, s_.iterations, out); }

bool ContourTracer::tangent(const Vec3d& p, Vec3d& t) const {
  const FieldDerivatives d = field_(p);
  t = d.gradient.cross(c_.gradient(p, d));
  const double l = t.length();
  if (!(l > 0)) return false;
  t /= l;
  return true;
}

bool ContourTracer::follow(const Vec3d& start, Vec3d t, uint32_t curve, Grid& grid, std::vector<Vec3d>& out) const {
  const double full = s_.step, finest = full / kMaxHalvings;
  // A turn sharper than this in one step is more than the step resolves: the
  // step halves (a speck's outline a few steps round), and at the finest
  // step the curve ends (a cusp of the conditions, or Newton landing on a
  // neighbouring branch).
  const double minCos = std::cos(30.0 * M_PI / 180.0);
  Vec3d p = start;
  const uint32_t first = grid.serial;
  size_t n = 0;
  double h = full;
  while (grid.serial < s_.maxPoints) {
    Vec3d q, tq;
    bool ok = correct(p + t * h, h, 8, q);
    if (ok) {
      // Forward, by about a step: a corrector that lands behind p, or far
      // off, has jumped to another branch of the conditions.
      const double moved = (q - p).length(), ahead = (q - p).dot(t);
      ok = ahead > 0.5 * h && moved < 2.0 * h && tangent(q, tq);
    }
    if (ok && tq.dot(t) < 0) tq = -tq;
    if (!ok || tq.dot(t) < minCos) {
      if (h <= finest * 1.001) break;
      h *= 0.5;
      continue;
    }
    ++n;
    if (n > 3 && (q - start).length() < h) return true;
    // Meeting a curve: any point of another curve, or of this one from
    // more than a few steps back, within half a step.
    const uint32_t recent = grid.serial > first + 6 ? grid.serial - 6 : first;
    if (grid.any(q, 0.5 * h, [&](const Grid::Entry& e) { return e.curve != curve || e.serial < recent; })) {
      out.push_back(q);
      break;
    }
    out.push_back(q);
    grid.add(q, curve);
    p = q;
    t = tq;
    h = std::min(full, 2.0 * h);
  }
  return false;
}

std::vector<ContourCurve> ContourTracer::trace(const std::vector<std::vector<Vec3d>>& groups, int threads) const {
  Grid grid;
  grid.cell = s_.step;
  std::vector<ContourCurve> curves;
  for (const auto& group : groups) {
    std::vector<Vec3d> seeds;
    if (curves.empty()) {
      seeds = group;
    } else {
      const double reach = std::min(s_.seedReach, s_.step);
      for (const Vec3d& p : group)
        if (!grid.any(p, reach, [](const Grid::Entry&) { return true; })) seeds.push_back(p);
    }
    std::vector<Vec3d> on(seeds.size());
    std::vector<uint8_t> ok(seeds.size(), 0);
    parallelFor(seeds.size(), threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) ok[i] = project(seeds[i], on[i]);
    });
    for (size_t i = 0; i < seeds.size() && grid.serial < s_.maxPoints; ++i) {
      if (!ok[i]) continue;
      const Vec3d& p = on[i];
      if (grid.any(p, s_.step, [](const Grid::Entry&) { return true; })) continue;
      Vec3d t;
      if (!tangent(p, t)) continue;
      const uint32_t id = uint32_t(curves.size());
      grid.add(p, id);
      std::vector<Vec3d> fwd, bwd;
      ContourCurve c;
      c.closed = follow(p, t, id, grid, fwd);
      if (!c.closed) follow(p, -t, id, grid, bwd);
      c.points.reserve(fwd.size() + bwd.size() + 1);
      c.points.assign(bwd.rbegin(), bwd.rend());
      c.points.push_back(p);
      c.points.insert(c.points.end(), fwd.begin(), fwd.end());
      curves.push_back(std::move(c));
    }
  }
  return curves;
}

}  // namespace vf
