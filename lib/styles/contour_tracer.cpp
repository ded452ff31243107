#include "styles/contour_tracer.h"

#include <algorithm>
#include <cmath>
#include <climits>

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
// Traced points binned by cells one step wide: "does a curve pass here".
// Open addressing on the cell key with the entries of a cell chained
// through one flat array: the trace asks this at every point, and a hash
// map of vectors spent a quarter of the trace in lookups and allocations.
struct ContourTracer::Grid {
  struct Entry {
    Vec3d p;
    uint32_t curve;
    uint32_t serial;
    uint32_t next;  // the cell's next entry, or kEnd
  };
  static constexpr uint32_t kEnd = ~0u;
  double cell;
  std::vector<Entry> entries;
  std::vector<int64_t> keys;   // kFree where the slot is empty
  std::vector<uint32_t> heads;
  size_t used = 0;
  uint32_t serial = 0;
  static constexpr int64_t kFree = INT64_MIN;

  explicit Grid(double c) : cell(c), keys(1024, kFree), heads(1024, kEnd) {}

  static int64_t key(int x, int y, int z) {
    return (int64_t(x) & 0x1fffff) | ((int64_t(y) & 0x1fffff) << 21) | ((int64_t(z) & 0x1fffff) << 42);
  }
  size_t slot(int64_t k) const {
    uint64_t h = uint64_t(k) * 0x9E3779B97F4A7C15ull;
    size_t i = size_t(h >> 20) & (keys.size() - 1);
    while (keys[i] != kFree && keys[i] != k) i = (i + 1) & (keys.size() - 1);
    return i;
  }
  void grow() {
    std::vector<int64_t> oldKeys(keys.size() * 2, kFree);
    std::vector<uint32_t> oldHeads(heads.size() * 2, kEnd);
    oldKeys.swap(keys);
    oldHeads.swap(heads);
    for (size_t i = 0; i < oldKeys.size(); ++i)
      if (oldKeys[i] != kFree) {
        const size_t j = slot(oldKeys[i]);
        keys[j] = oldKeys[i];
        heads[j] = oldHeads[i];
      }
  }
  void add(const Vec3d& p, uint32_t curve) {
    if (2 * (used + 1) > keys.size()) grow();
    const int64_t k = key(int(std::floor(p[0] / cell)), int(std::floor(p[1] / cell)), int(std::floor(p[2] / cell)));
    const size_t i = slot(k);
    if (keys[i] == kFree) {
      keys[i] = k;
      ++used;
    }
    entries.push_back({p, curve, serial++, heads[i]});
    heads[i] = uint32_t(entries.size() - 1);
  }
  // Calls f(entry) for the entries within r of p until f returns true.
  template <class F>
  bool any(const Vec3d& p, double r, F&& f) const {
    // Only the cells the ball of radius r overlaps: 1 to 8 for r ≤ half a cell.
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = int(std::floor((p[a] - r) / cell));
      hi[a] = int(std::floor((p[a] + r) / cell));
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const size_t i = slot(key(x, y, z));
          if (keys[i] == kFree) continue;
          for (uint32_t e = heads[i]; e != kEnd; e = entries[e].next)
            if ((entries[e].p - p).lengthSqr() <= r * r && f(entries[e])) return true;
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

bool ContourTracer::correct(const Vec3d& p, double reach, int iterations, Vec3d& out, Vec3d* tangent) const {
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
      // The tangent from the derivatives a last step of under `done` ago:
      // the same direction to far below the trace's own error, one field
      // evaluation fewer per point.
      if (tangent) {
        *tangent = a.cross(b);
        const double l = tangent->length();
        if (!(l > 0)) return false;
        *tangent /= l;
      }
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
  int hidden = 0;
  double h = full;
  while (grid.serial < s_.maxPoints) {
    Vec3d q, tq;
    bool ok = correct(p + t * h, h, 8, q, &tq);
    if (ok) {
      // Forward, by about a step: a corrector that lands behind p, or far
      // off, has jumped to another branch of the conditions.
      const double moved = (q - p).length(), ahead = (q - p).dot(t);
      ok = ahead > 0.5 * h && moved < 2.0 * h;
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
    if (s_.maySee) {
      hidden = s_.maySee(q) ? 0 : hidden + 1;
      if (hidden > s_.hiddenRun) break;
    }
    p = q;
    t = tq;
    h = std::min(full, 2.0 * h);
  }
  return false;
}

std::vector<ContourCurve> ContourTracer::trace(const std::vector<std::vector<Vec3d>>& groups, int threads) const {
  Grid grid(s_.step);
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
