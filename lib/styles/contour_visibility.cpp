#include "styles/contour_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "core/parallel.h"
#include "particles/domain.h"
#include "view/cell_ranges.h"
#include "view/cone_splat.h"
#include "view/trilinear_ray.h"
#include "volume/volume.h"

namespace vf {
namespace {

// Half a voxel off the surface: past the trilinear surface's own wobble at
// a grazing angle, well inside the 2-pixel tolerance pictures are judged at.
constexpr double kOffsetVoxels = 0.5;

}  // namespace

bool depthsShow(const IdBuffer& b, const Camera& cam, const Vec3d& p, double slack) {
  const auto q = cam.project(p);
  if (!q.inFront) return false;
  const int px = int(std::floor(q.x * b.width / cam.pageWidth())), py = int(std::floor(q.y * b.height / cam.pageHeight()));
  for (int y = py - 1; y <= py + 1; ++y)
    for (int x = px - 1; x <= px + 1; ++x) {
      if (x < 0 || y < 0 || x >= b.width || y >= b.height) return true;  // off the buffer: nothing drawn there hides it
      if (double(b.depth[size_t(y) * size_t(b.width) + size_t(x)]) >= q.depth - slack) return true;
    }
  return false;
}

std::vector<uint8_t> contourPointsSeen(const std::vector<Vec3d>& points, const ContourSight& s, int threads) {
  std::vector<uint8_t> seen(points.size(), 0);
  const Volume& v = *s.volume;
  const double voxel = v.meanVoxelInWindow();
  std::shared_ptr<const CellRanges> ranges =
      s.session ? cellRanges(*s.session, v, threads) : std::make_shared<const CellRanges>(v, threads);
  const std::vector<double> iso{s.iso};
  const TrilinearField field(v, iso, ranges.get());
  const Camera& cam = *s.camera;
  parallelFor(points.size(), threads, [&](size_t b, size_t e) {
    uint8_t scratch[1];
    for (size_t i = b; i < e; ++i) {
      const Vec3d& p = points[i];
      if (s.depths && !depthsShow(*s.depths, cam, p, s.slack)) continue;
      if (!field.walkable()) {
        seen[i] = 1;
        continue;
      }
      const Vec3d g = v.gradient(p);
      const double gl = g.length();
      const Vec3d o = gl > 0 ? p - g * (kOffsetVoxels * voxel / gl) : p;
      const Vec3d eye = cam.toEye(o);
      double end = field.exitDistance(o, eye);
      if (cam.perspective()) end = std::min(end, (cam.eye() - o).length());
      if (s.domain && !s.domain->empty()) end = s.domain->reach(o, eye, end, voxel);
      if (field.hidden(o, eye, end, 0, 0.0, scratch)) continue;
      if (s.minJump > 0) {
        const Vec3d away = -eye;
        const double back = std::min(s.minJump, field.exitDistance(o, away));
        if (back > 0 && field.hidden(o, away, back, 0, 0.0, scratch)) continue;
      }
      seen[i] = 1;
    }
  });
  // Other surfaces of the group (a skin over the bone), grouped by volume and
  // domain as the near-field check groups them: a surface hides only inside
  // its own swarm's domain (a skin a clip cut away hides nothing there).
  if (!s.occluders.empty()) {
    std::vector<Vec3f> from(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const Vec3d g = v.gradient(points[i]);
      const double gl = g.length();
      from[i] = Vec3f(gl > 0 ? points[i] - g * (kOffsetVoxels * voxel / gl) : points[i]);
    }
    std::vector<bool> done(s.occluders.size(), false);
    for (size_t a = 0; a < s.occluders.size(); ++a) {
      if (done[a]) continue;
      std::vector<double> iso;
      for (size_t b = a; b < s.occluders.size(); ++b)
        if (!done[b] && s.occluders[b].volume == s.occluders[a].volume && s.occluders[b].domain == s.occluders[a].domain) {
          if (std::find(iso.begin(), iso.end(), s.occluders[b].iso) == iso.end()) iso.push_back(s.occluders[b].iso);
          done[b] = true;
        }
      const Volume& ov = *s.occluders[a].volume;
      std::shared_ptr<const CellRanges> r = s.session ? cellRanges(*s.session, ov, threads) : nullptr;
      const std::vector<uint8_t> hidden =
          nearFieldHidden(ov, iso, from, seen, cam, std::numeric_limits<double>::infinity(), 0.0, threads,
                          s.occluders[a].domain, r.get());
      for (size_t i = 0; i < points.size(); ++i)
        if (hidden[i]) seen[i] = 0;
    }
  }
  return seen;
}

}  // namespace vf
