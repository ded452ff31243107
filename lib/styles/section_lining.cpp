#include "styles/section_lining.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "volume/volume.h"

namespace vf {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Along a page line, steps cover at most this much of the plane (voxels):
// a face thinner than that between two steps may be missed.
constexpr double kStepVoxels = 0.25;
// A plane seen more nearly edge-on than this (sin of 1°) is a sliver on the
// page, and its steps would be tiny: it is not lined.
constexpr double kMinFacing = 0.0175;
// Runs shorter than this on the page (points) are specks at tangencies.
constexpr double kMinRunPt = 0.05;

}  // namespace

std::vector<std::vector<Vec3d>> sectionLines(const Volume& volume, const CutPlane& plane,
                                             const std::function<bool(const Vec3d&)>& inFace, const Camera& cam,
                                             const LiningSettings& s, int threads) {
  std::vector<std::vector<Vec3d>> out;
  if (!(s.spacing > 0)) return out;
  Vec3d n = plane.normal;
  n.normalize();
  const double facing = std::abs(n.dot(cam.toEye(plane.point)));
  if (facing < kMinFacing) return out;
  // The plane's polygon in the volume's box: where each of the box's 12
  // edges crosses it.
  const Vec3d ext = volume.windowExtent();
  auto corner = [&](int c) { return Vec3d(c & 1 ? ext[0] : 0.0, c & 2 ? ext[1] : 0.0, c & 4 ? ext[2] : 0.0); };
  std::vector<Vec3d> poly;
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 3; ++a) {
      if (c & (1 << a)) continue;
      const Vec3d p0 = corner(c), p1 = corner(c | (1 << a));
      const double d0 = (p0 - plane.point).dot(n), d1 = (p1 - plane.point).dot(n);
      if ((d0 < 0) == (d1 < 0) && d0 != 0.0) continue;
      poly.push_back(d0 == d1 ? p0 : p0 + (p1 - p0) * (d0 / (d0 - d1)));
    }
  if (poly.empty()) return out;
  const double w = cam.pageWidth(), h = cam.pageHeight(), sc = cam.scale();
  const bool persp = cam.perspective();
  // The perspective eye's distance to its image plane, in window units: the
  // camera projects x = w/2 + scale·D·(d·right)/(d·forward).
  const double D = persp ? (cam.project(cam.eye() + cam.forward() + cam.right()).x - 0.5 * w) / sc : 1.0;
  // The page box the polygon covers (the whole page when part of it lies
  // behind a perspective eye), and the largest page scale on it.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300, nearest = 1e300;
  bool behind = false;
  for (const Vec3d& p : poly) {
    const Camera::Projected q = cam.project(p);
    behind = behind || !q.inFront;
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    nearest = std::min(nearest, q.depth);
  }
  if (behind) x0 = 0, y0 = 0, x1 = w, y1 = h;
  x0 = std::max(x0, 0.0), y0 = std::max(y0, 0.0), x1 = std::min(x1, w), y1 = std::min(y1, h);
  if (!(x0 < x1 && y0 < y1)) return out;
  const double pageScale = persp ? sc * D / std::max(nearest, 1e-3 * D) : sc;
  const double step = kStepVoxels * volume.meanVoxelInWindow() * pageScale * facing;
  // A page point back on the plane, along its line of sight.
  auto back = [&](double x, double y, Vec3d& p) {
    const double rx = (x - 0.5 * w) / sc, ry = (0.5 * h - y) / sc;
    const Vec3d o = persp ? cam.eye() : cam.eye() + cam.right() * rx + cam.up() * ry;
    const Vec3d d = persp ? cam.forward() + cam.right() * (rx / D) + cam.up() * (ry / D) : cam.forward();
    const double dn = d.dot(n);
    if (std::abs(dn) < 1e-12) return false;
    const double t = (plane.point - o).dot(n) / dn;
    if (persp && t <= 0) return false;
    p = o + d * t;
    return true;
  };
  // Lines q0 + m·(k·spacing) + d·t, page y pointing down.
  const double th = s.angleDeg * kPi / 180.0;
  const double dx = std::cos(th), dy = -std::sin(th), mx = -dy, my = dx;
  const Camera::Projected a = cam.project(plane.point);
  const double qx = a.inFront ? a.x : 0.5 * w, qy = a.inFront ? a.y : 0.5 * h;
  double mlo = 1e300, mhi = -1e300, tlo = 1e300, thi = -1e300;
  for (int c = 0; c < 4; ++c) {
    const double x = (c & 1 ? x1 : x0) - qx, y = (c & 2 ? y1 : y0) - qy;
    mlo = std::min(mlo, x * mx + y * my), mhi = std::max(mhi, x * mx + y * my);
    tlo = std::min(tlo, x * dx + y * dy), thi = std::max(thi, x * dx + y * dy);
  }
  const long k0 = long(std::ceil(mlo / s.spacing)), k1 = long(std::floor(mhi / s.spacing));
  if (k1 < k0) return out;
  const size_t lines = size_t(k1 - k0 + 1);
  const long steps = std::max(1L, long(std::ceil((thi - tlo) / step)));
  std::vector<std::vector<std::vector<Vec3d>>> perLine(lines);
  parallelFor(lines, threads, [&](size_t b, size_t e) {
    for (size_t li = b; li < e; ++li) {
      const double off = double(k0 + long(li)) * s.spacing;
      const double ox = qx + mx * off, oy = qy + my * off;
      auto at = [&](double t, Vec3d& p) { return back(ox + dx * t, oy + dy * t, p); };
      auto in = [&](double t) {
        Vec3d p;
        return at(t, p) && inFace(p);
      };
      auto edge = [&](double lo, double hi) {  // in(lo) != in(hi)
        const bool first = in(lo);
        for (int k = 0; k < 24; ++k) {
          const double mid = 0.5 * (lo + hi);
          (in(mid) == first ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
      };
      auto tOf = [&](long i) { return i >= steps ? thi : tlo + double(i) * step; };
      bool inside = in(tlo);
      double from = tlo;
      std::vector<double> inner;  // every other step inside the run: half a voxel apart at most
      auto finish = [&](double to) {
        if (to - from < kMinRunPt) return;
        std::vector<Vec3d> run;
        Vec3d p;
        if (at(from, p)) run.push_back(p);
        for (double t : inner)
          if (at(t, p)) run.push_back(p);
        if (at(to, p)) run.push_back(p);
        if (run.size() >= 2) perLine[li].push_back(std::move(run));
      };
      for (long i = 1; i <= steps; ++i) {
        const double t = tOf(i);
        const bool now = in(t);
        if (now != inside) {
          const double x = edge(tOf(i - 1), t);
          if (inside) finish(x);
          inner.clear();
          inside = now;
          from = x;
        } else if (now && i % 2 == 0 && i < steps) {
          inner.push_back(t);
        }
      }
      if (inside) finish(thi);
    }
  });
  for (auto& l : perLine)
    for (auto& r : l) out.push_back(std::move(r));
  return out;
}

}  // namespace vf
