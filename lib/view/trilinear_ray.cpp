#include "view/trilinear_ray.h"

#include "particles/domain.h"

#include <memory>

#include "core/parallel.h"
#include "view/shell_depth.h"

namespace vf {

int surfacePoint(const Volume& vol, const TrilinearField& f, const std::vector<double>& iso, const Vec3d& p,
                 double voxel, Vec3d& s) {
  s = p;
  if (iso.empty()) return -1;
  const double value = f.at(p);
  size_t own = 0;
  for (size_t k = 1; k < iso.size(); ++k)
    if (std::abs(value - iso[k]) < std::abs(value - iso[own])) own = k;
  const Vec3d g = vol.gradient(p);
  const double gl = g.length();
  if (!(gl > 0.0) || !std::isfinite(gl)) return -1;
  // Inside, the surface should lie down the gradient, outside up it; the
  // nearer crossing either way wins.
  const Vec3d dir = (value >= iso[own] ? -g : g) / gl;
  double reach = kSurfaceReachVoxels * voxel, t;
  bool found = false;
  if (f.firstCrossing(p, dir, reach, iso[own], t)) {
    s = p + dir * t;
    reach = t;
    found = true;
  }
  if (f.firstCrossing(p, -dir, reach, iso[own], t) && (!found || t < reach)) {
    s = p - dir * t;
    found = true;
  }
  return found ? int(own) : -1;
}

namespace {

// The line of sight from s towards the eye, at most `length` long: under
// perspective it also ends at the eye.
struct Sight {
  Vec3d dir;
  double end;
};
Sight sightFrom(const Camera& cam, const Vec3d& s, double length) {
  return {cam.toEye(s), cam.perspective() ? std::min(length, (cam.eye() - s).length()) : length};
}

bool walkFrom(const TrilinearField& f, const Vec3d& s, int own, const Camera& cam, double length, double tolerance,
              uint8_t* scratch) {
  const Sight sight = sightFrom(cam, s, length);
  return f.hidden(s, sight.dir, sight.end, own, tolerance, scratch);
}

}  // namespace

bool nearFieldWalk(const Volume& vol, const TrilinearField& f, const std::vector<double>& iso, const Vec3d& p,
                   const Camera& cam, double length, double tolerance, uint8_t* scratch, Vec3d& s) {
  const int own = surfacePoint(vol, f, iso, p, vol.meanVoxelInWindow(), s);
  return walkFrom(f, s, own, cam, length, tolerance, scratch);
}

void findSurfaceAnchors(const Volume& vol, const std::vector<double>& iso, const std::vector<Vec3f>& position,
                        const std::vector<uint8_t>* want, int threads, SurfaceAnchors& into) {
  const size_t n = position.size();
  if (into.found.size() != n) {
    into.point.assign(n, Vec3d(0.0));
    into.own.assign(n, -1);
    into.found.assign(n, 0);
  }
  const TrilinearField field(vol, iso);
  const double voxel = vol.meanVoxelInWindow();
  parallelFor(n, resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      if (into.found[i] || (want && !(*want)[i])) continue;
      const Vec3d p(position[i]);
      if (field.walkable())
        into.own[i] = surfacePoint(vol, field, iso, p, voxel, into.point[i]);
      else
        into.point[i] = p;
      into.found[i] = 1;
    }
  });
}

std::vector<uint8_t> nearFieldHidden(const Volume& vol, const std::vector<double>& iso,
                                     const std::vector<Vec3f>& position, const std::vector<uint8_t>& candidate,
                                     const Camera& cam, double length, double tolerance, int threads,
                                     const FlyDomain* domain, const CellRanges* ranges,
                                     const SurfaceAnchors* anchors) {
  std::vector<uint8_t> out(position.size(), 0);
  const TrilinearField field(vol, iso, ranges);
  if (!field.walkable() || !(length > 0.0) || iso.empty()) return out;
  if (anchors && anchors->point.size() != position.size()) anchors = nullptr;
  // Past the shell's depth over its pixel a ray meets no surface, so each
  // walk ends there (a little beyond, for rounding), never before its own
  // material's tolerance.
  std::unique_ptr<ShellDepth> shell;
  if (ranges) shell = std::make_unique<ShellDepth>(*ranges->shell(vol, iso, threads), vol, cam, threads);
  const double voxel = vol.meanVoxelInWindow(), beyond = 0.1 * voxel;
  constexpr int kProbes = 6;
  constexpr double kProbeAfterVoxels = 3.0;
  parallelFor(position.size(), resolveThreads(threads), [&](size_t b, size_t e) {
    std::vector<uint8_t> scratch(iso.size() + 1);
    Vec3d s;
    const double step = 0.5 * voxel;
    for (size_t i = b; i < e; ++i) {
      if (!candidate[i]) continue;
      const Vec3d p(position[i]);
      // The domain is marched in steps: bound an unbounded walk by the box
      // (a voxel past it, as the walk starts from the surface point).
      double reach = length;
      if (domain) {
        const Vec3d dir = cam.toEye(p);
        reach = domain->reach(p, dir, std::min(length, field.exitDistance(p, dir) + 2.0 * step), step);
      }
      if (!(reach > 0.0)) continue;
      int own;
      if (anchors) {
        s = anchors->point[i];
        own = anchors->own[i];
      } else {
        own = surfacePoint(vol, field, iso, p, voxel, s);
      }
      const double ahead = shell ? shell->reach(s) : 0.0;
      if (shell) reach = std::min(reach, std::max(ahead, tolerance) + beyond);
      const Sight sight = sightFrom(cam, s, reach);
      // Far ahead of its own surface something else covers the fly's pixel:
      // if the ray is inside it just behind its nearest depth, the walk
      // would meet it.
      if (shell && ahead > kProbeAfterVoxels * voxel && ahead < reach) {
        double ts[kProbes];
        for (int j = 0; j < kProbes; ++j) ts[j] = ahead - (0.3 + 0.4 * j) * voxel;
        if (field.surelyHidden(s, sight.dir, sight.end, own, tolerance, ts, kProbes)) {
          out[i] = 1;
          continue;
        }
      }
      out[i] = field.hidden(s, sight.dir, sight.end, own, tolerance, scratch.data());
    }
  });
  return out;
}

}  // namespace vf
