#include "styles/clip_sight.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/parallel.h"
#include "particles/domain.h"
#include "view/cell_ranges.h"
#include "view/trilinear_ray.h"
#include "volume/volume.h"

namespace vf {
namespace {

// Past the point's own surface and the plane it lies on: a cut outline lies
// on its swarm's iso-surface, exactly on the clip's boundary.
constexpr double kStartVoxels = 0.5;
// The domain is tested along the ray this often (voxels), its edges then
// found by bisection: regions and clips are smooth at this scale.
constexpr double kDomainStepVoxels = 0.5;

struct Walker {
  const TrilinearField* field;
  double iso;
  const FlyDomain* domain;
  double voxel;

  // Whether the ray s + t e, t in [0, len], leaves the material (value >=
  // iso) with increasing t: a surface facing the eye.
  bool exits(const Vec3d& s, const Vec3d& e, double len) const {
    double t = 0.0, cross = 0.0;
    // Outside, a way in first; the walk's answer lies just outside it, so
    // the search for the way out restarts a hair further on. A tangency
    // (in and straight out again) may take a few rounds.
    for (int round = 0; round < 8 && t < len; ++round) {
      const Vec3d a = s + e * t;
      if (field->at(a) >= iso) return field->firstCrossing(a, e, len - t, iso, cross);
      if (!field->firstCrossing(a, e, len - t, iso, cross)) return false;
      t += cross + 1e-7 * voxel;
    }
    return false;
  }

  bool hides(const Vec3d& p, const Vec3d& e, double end) const {
    const double t0 = kStartVoxels * voxel;
    if (end <= t0) return false;
    const Vec3d s = p + e * t0;
    const double len = end - t0;
    // No crossing at all along the whole ray: nothing to hide behind,
    // whatever the domain.
    uint8_t scratch[1];
    if (!field->hidden(s, e, len, -1, 0.0, scratch)) return false;
    if (!domain || domain->empty()) return exits(s, e, len);
    // The domain's spans along the ray, each walked on its own.
    const double h = kDomainStepVoxels * voxel;
    auto in = [&](double t) { return domain->contains(s + e * t); };
    auto edge = [&](double lo, double hi) {  // in(lo) != in(hi): where it changes
      const bool a = in(lo);
      for (int k = 0; k < 30; ++k) {
        const double m = 0.5 * (lo + hi);
        (in(m) == a ? lo : hi) = m;
      }
      return 0.5 * (lo + hi);
    };
    bool inside = in(0.0);
    double from = 0.0, prev = 0.0;
    for (double t = std::min(h, len);; t = std::min(t + h, len)) {
      const bool now = in(t);
      if (now != inside) {
        const double x = edge(prev, t);
        if (inside && exits(s + e * from, e, x - from)) return true;
        inside = now;
        from = x;
      }
      prev = t;
      if (t >= len) break;
    }
    return inside && exits(s + e * from, e, len - from);
  }
};

}  // namespace

std::vector<uint8_t> cutPointsSeen(const std::vector<Vec3d>& points, const std::vector<CutOccluder>& occluders,
                                   const Camera& camera, Session* session, int threads) {
  std::vector<uint8_t> seen(points.size(), 1);
  if (points.empty() || occluders.empty()) return seen;
  // TrilinearField keeps a reference to its iso-values: they live here.
  std::vector<std::vector<double>> isos;
  isos.reserve(occluders.size());
  std::vector<std::shared_ptr<const CellRanges>> ranges;
  std::vector<std::unique_ptr<TrilinearField>> fields;
  std::vector<Walker> walkers;
  for (const CutOccluder& o : occluders) {
    isos.push_back({o.iso});
    ranges.push_back(session ? cellRanges(*session, *o.volume, threads)
                             : std::make_shared<const CellRanges>(*o.volume, threads));
    fields.push_back(std::make_unique<TrilinearField>(*o.volume, isos.back(), ranges.back().get()));
    if (!fields.back()->walkable()) continue;
    walkers.push_back({fields.back().get(), o.iso, o.domain, o.volume->meanVoxelInWindow()});
  }
  parallelFor(points.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d& p = points[i];
      const Vec3d eye = camera.toEye(p);
      for (const Walker& w : walkers) {
        double end = w.field->exitDistance(p, eye);
        if (camera.perspective()) end = std::min(end, (camera.eye() - p).length());
        if (w.hides(p, eye, end)) {
          seen[i] = 0;
          break;
        }
      }
    }
  });
  return seen;
}

}  // namespace vf
