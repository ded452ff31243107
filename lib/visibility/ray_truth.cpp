#include "visibility/ray_truth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>

#include <embree3/rtcore.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/task_arena.h>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "core/error.h"
#include "core/parallel.h"
#include "volume/volume_grid.h"

namespace vf {

struct IsoSurfaceTruth::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Embree reports errors through a C callback; throwing out of it would
  // unwind through Embree's frames, so it only records the first one and
  // check() throws on our side of the call.
  std::mutex mutex;
  std::string error;

  static void onError(void* self, RTCError code, const char* message) {
    auto* e = static_cast<Embree*>(self);
    std::lock_guard<std::mutex> lock(e->mutex);
    if (!e->error.empty()) return;
    std::ostringstream o;
    o << "Embree error " << int(code) << ": " << (message ? message : "(no message)");
    e->error = o.str();
  }
  void check(const char* during) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error.empty()) internalError(std::string("ray-cast visibility truth, ") + during + ": " + error);
  }
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The volume's values in index space with one more layer on every side that
// repeats the border voxel, as Volume::value's clamping does. Without it the
// grid's background (0, below every iso-value) would close each surface that
// reaches the border with a cap that particles never sit on and that would
// hide what lies behind it.
openvdb::FloatGrid::Ptr paddedIndexGrid(const Volume& v) {
  openvdb::FloatGrid::Ptr grid = volumeGrid(v)->deepCopy();
  // Index space, so the clipping below compares against voxel indices.
  grid->setTransform(openvdb::math::Transform::createLinearTransform(1.0));
  const int nx = int(v.dims()[0]), ny = int(v.dims()[1]), nz = int(v.dims()[2]);
  const std::vector<float>& dense = v.dense();
  auto acc = grid->getAccessor();
  auto pad = [&](int i, int j, int k) {
    const size_t ci = size_t(std::clamp(i, 0, nx - 1)), cj = size_t(std::clamp(j, 0, ny - 1)),
                 ck = size_t(std::clamp(k, 0, nz - 1));
    acc.setValueOn(openvdb::Coord(i, j, k), dense[ci + size_t(nx) * (cj + size_t(ny) * ck)]);
  };
  for (int k = -1; k <= nz; ++k)
    for (int j = -1; j <= ny; ++j) {
      if (j >= 0 && j < ny && k >= 0 && k < nz) {
        pad(-1, j, k);
        pad(nx, j, k);
      } else {
        for (int i = -1; i <= nx; ++i) pad(i, j, k);
      }
    }
  return grid;
}

struct Mesh {
  std::vector<Vec3f> points;  // window coordinates
  std::vector<openvdb::Vec3I> triangles;
};

// Meshes one iso-value of the padded grid into `mesh`. volumeToMesh puts one
// vertex in each cell the surface crosses, at the mean of its edge crossings.
// Along an axis of n voxels a pad cell's vertex therefore lies at exactly
// -0.5 or n - 0.5 (the pad repeats the border, so only the cell's two faces
// have crossings and they coincide), and a vertex of the cap between pad and
// background at or beyond -1 or n (at exactly -1 or n where a border voxel
// equals the iso-value, common with integer data). Polygons with a cap
// vertex are dropped, telling them apart halfway between; pad vertices are
// clamped onto the border face, which is where the extruded surface meets it.
void meshIso(const Volume& v, const openvdb::FloatGrid& grid, double iso, Mesh& mesh) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, 0.0, false);
  if (points.empty()) return;

  Vec3d hi;
  for (int a = 0; a < 3; ++a) hi[a] = double(v.dims()[a]) - 1.0;
  std::vector<uint8_t> inCap(points.size());
  std::vector<uint32_t> remap(points.size(), UINT32_MAX);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    bool cap = false;
    for (int a = 0; a < 3; ++a) cap |= p[a] < -0.75f || double(p[a]) > hi[a] + 0.75;
    inCap[i] = cap;
  }
  auto vertex = [&](uint32_t i) {
    if (remap[i] == UINT32_MAX) {
      Vec3d ijk;
      for (int a = 0; a < 3; ++a) ijk[a] = std::clamp(double(points[i][a]), 0.0, hi[a]);
      if (mesh.points.size() >= size_t(UINT32_MAX)) internalError("ray-cast visibility truth: mesh too large");
      remap[i] = uint32_t(mesh.points.size());
      mesh.points.push_back(Vec3f(v.indexToWindow(ijk)));
    }
    return remap[i];
  };
  for (const auto& t : triangles) {
    if (inCap[t[0]] || inCap[t[1]] || inCap[t[2]]) continue;
    mesh.triangles.emplace_back(vertex(t[0]), vertex(t[1]), vertex(t[2]));
  }
  for (const auto& q : quads) {
    if (inCap[q[0]] || inCap[q[1]] || inCap[q[2]] || inCap[q[3]]) continue;
    const uint32_t a = vertex(q[0]), b = vertex(q[1]), c = vertex(q[2]), d = vertex(q[3]);
    mesh.triangles.emplace_back(a, b, c);
    mesh.triangles.emplace_back(a, c, d);
  }
}

}  // namespace

IsoSurfaceTruth::IsoSurfaceTruth(const Volume& v, const std::vector<double>& isoNormalised, int threads)
    : rt_(std::make_unique<Embree>()), volume_(&v), iso_(isoNormalised) {
  for (double iso : isoNormalised)
    if (!std::isfinite(iso)) badInput("ray-cast visibility truth: iso-value is not a finite number");
  // Both volumeToMesh and Embree's BVH builder run on TBB. An arena bounds
  // them without Embree's "threads=" device setting, which would install a
  // process-wide tbb::global_control for as long as the device lives.
  tbb::task_arena arena(resolveThreads(threads));

  const auto t0 = Clock::now();
  Mesh mesh;
  if (!isoNormalised.empty()) {
    arena.execute([&] {
      const openvdb::FloatGrid::Ptr grid = paddedIndexGrid(v);
      for (double iso : iso_) meshIso(v, *grid, iso, mesh);
    });
  }
  triangles_ = mesh.triangles.size();
  meshSeconds_ = secondsSince(t0);

  const auto t1 = Clock::now();
  rt_->device = rtcNewDevice(nullptr);
  if (!rt_->device)
    internalError("ray-cast visibility truth: Embree device creation failed (error " +
                  std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(rt_->device, &Embree::onError, rt_.get());
  rt_->scene = rtcNewScene(rt_->device);
  // Robust mode keeps rays through the shared edge of two triangles from
  // slipping between them, which would show a particle behind a closed
  // surface (still not perfectly watertight: Embree issue #387; no leak in
  // the tests' tens of thousands of rays through closed spheres).
  rtcSetSceneFlags(rt_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rt_->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (triangles_ > 0) {
    RTCGeometry geom = rtcNewGeometry(rt_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), mesh.points.size()));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), mesh.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      rt_->check("allocating the mesh buffers");
      internalError("ray-cast visibility truth: Embree could not allocate the mesh buffers");
    }
    for (size_t i = 0; i < mesh.points.size(); ++i)
      for (int a = 0; a < 3; ++a) vb[3 * i + a] = mesh.points[i][a];
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int a = 0; a < 3; ++a) ib[3 * i + a] = mesh.triangles[i][a];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(rt_->scene, geom);
    rtcReleaseGeometry(geom);  // the scene holds it now
  }
  arena.execute([&] { rtcCommitScene(rt_->scene); });
  rt_->check("building the BVH");
  bvhSeconds_ = secondsSince(t1);
}

IsoSurfaceTruth::~IsoSurfaceTruth() = default;

namespace {

// The trilinear field of Volume::valueIndex in double precision, walked
// along rays cell by cell. Along a ray the interpolant in one cell is a
// cubic in the ray parameter, so its range over the cell, and where it first
// crosses a value, are found exactly (to rounding), not by sampling.
class TrilinearField {
 public:
  TrilinearField(const Volume& v, const std::vector<double>& iso)
      : data_(v.dense().data()), iso_(iso), ipw_(v.windowToIndex(Vec3d(1.0))) {
    for (int a = 0; a < 3; ++a) {
      n_[a] = v.dims()[a];
      walkable_ = walkable_ && n_[a] >= 2;
    }
    stride_[0] = 1;
    stride_[1] = n_[0];
    stride_[2] = n_[0] * n_[1];
  }
  // False when an axis has a single voxel: no cells to walk.
  bool walkable() const { return walkable_; }

  // Value at window point w, clamped to the box like Volume::value.
  double at(const Vec3d& w) const {
    double q[3];
    size_t c[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = std::clamp(w[a] * ipw_[a], 0.0, double(n_[a] - 1));
      c[a] = std::min(size_t(q[a]), n_[a] - 2);
      q[a] -= double(c[a]);
    }
    const float* p = data_ + c[0] + stride_[1] * c[1] + stride_[2] * c[2];
    const size_t sy = stride_[1], sz = stride_[2];
    const double c00 = p[0] + q[0] * (p[1] - p[0]);
    const double c10 = p[sy] + q[0] * (p[sy + 1] - p[sy]);
    const double c01 = p[sz] + q[0] * (p[sz + 1] - p[sz]);
    const double c11 = p[sz + sy] + q[0] * (p[sz + sy + 1] - p[sz + sy]);
    const double c0 = c00 + q[1] * (c10 - c00), c1 = c01 + q[1] * (c11 - c01);
    return c0 + q[2] * (c1 - c0);
  }

  // True when the ray s + t e (window units, e unit), t in [0, tEnd], meets
  // a surface: for iso-value `own` (-1: none), value >= iso somewhere at
  // t >= t0; for every other one, value - iso of another sign than where the
  // ray enters the box. Only the part inside the box counts. `scratch` holds
  // one byte per iso-value.
  bool hidden(const Vec3d& s, const Vec3d& e, double tEnd, int own, double t0, uint8_t* scratch) const {
    bool entered = false, hit = false;
    walk(s, e, tEnd, [&](const Cell& c) {
      if (!entered) {
        // Classes (value >= iso) the other iso-values start in.
        const double v0 = c.value(0.0);
        for (size_t k = 0; k < iso_.size(); ++k) scratch[k] = v0 >= iso_[k];
        entered = true;
      }
      bool open = false;
      for (size_t k = 0; k < iso_.size() && !open; ++k) {
        if (int(k) == own) open = c.tb >= t0 && c.hi >= iso_[k];
        else open = scratch[k] ? c.lo < iso_[k] : c.hi >= iso_[k];
      }
      if (!open) return false;  // the corners' range bounds the interpolant
      double poly[4], mn, mx;
      c.cubic(poly);
      cubicRange(poly, 0.0, c.tb - c.ta, mn, mx);
      for (size_t k = 0; k < iso_.size(); ++k)
        if (int(k) != own && (scratch[k] ? mn < iso_[k] : mx >= iso_[k])) return hit = true;
      if (own < 0 || c.tb < t0) return false;
      if (c.ta < t0) cubicRange(poly, t0 - c.ta, c.tb - c.ta, mn, mx);
      return hit = mx >= iso_[size_t(own)];
    });
    return hit;
  }

  // Along the ray s + t e, t in [0, tEnd], the first crossing out of the
  // class s is in for iso-value `iso` (inside: value >= iso): on success
  // tOut is a parameter just on the outside (value < iso) of it, within
  // 1e-12 window units.
  bool firstCrossing(const Vec3d& s, const Vec3d& e, double tEnd, double iso, double& tOut) const {
    const bool startInside = at(s) >= iso;
    bool found = false;
    walk(s, e, tEnd, [&](const Cell& c) {
      if (startInside ? c.lo >= iso : c.hi < iso) return false;
      double poly[4];
      c.cubic(poly);
      auto f = [&](double x) { return ((poly[3] * x + poly[2]) * x + poly[1]) * x + poly[0]; };
      auto crossed = [&](double x) { return (f(x) >= iso) != startInside; };
      double knots[4];
      int nk = 0;
      knots[nk++] = 0.0;
      double roots[2];
      const int nr = criticalPoints(poly, roots);
      for (int r = 0; r < nr; ++r)
        if (roots[r] > 0.0 && roots[r] < c.tb - c.ta) knots[nk++] = roots[r];
      if (nk == 3 && knots[2] < knots[1]) std::swap(knots[1], knots[2]);
      knots[nk++] = c.tb - c.ta;
      for (int k = 0; k + 1 < nk; ++k) {
        double a = knots[k], b = knots[k + 1];
        if (crossed(a)) {
          b = a;
          a = std::max(0.0, a - 1e-12);
        } else if (!crossed(b)) {
          continue;
        } else {
          // Monotone between knots: bisect the one crossing.
          for (int it = 0; it < 60 && b - a > 1e-13; ++it) {
            const double m = 0.5 * (a + b);
            (crossed(m) ? b : a) = m;
          }
        }
        tOut = c.ta + (startInside ? b : a);
        return found = true;
      }
      return false;
    });
    return found;
  }

 private:
  // One cell of a walk: the ray's parameter range in it, its corners' value
  // range, and the interpolant along the ray.
  struct Cell {
    const float* p;
    size_t sy, sz;
    double u, v, w;     // local coordinates at ta
    double du, dv, dw;  // per unit of t
    double ta, tb, lo, hi;
    double value(double x) const {
      const double a = u + du * x, b = v + dv * x, c = w + dw * x;
      const double c00 = p[0] + a * (p[1] - p[0]), c10 = p[sy] + a * (p[sy + 1] - p[sy]);
      const double c01 = p[sz] + a * (p[sz + 1] - p[sz]), c11 = p[sz + sy] + a * (p[sz + sy + 1] - p[sz + sy]);
      const double c0 = c00 + b * (c10 - c00), c1 = c01 + b * (c11 - c01);
      return c0 + c * (c1 - c0);
    }
    // The interpolant as poly[0] + poly[1] x + poly[2] x^2 + poly[3] x^3, x = t - ta.
    void cubic(double poly[4]) const {
      const double c000 = p[0], c100 = p[1], c010 = p[sy], c110 = p[sy + 1], c001 = p[sz], c101 = p[sz + 1],
                   c011 = p[sz + sy], c111 = p[sz + sy + 1];
      const double k1 = c100 - c000, k2 = c010 - c000, k3 = c001 - c000;
      const double k4 = c110 - c100 - c010 + c000, k5 = c101 - c100 - c001 + c000,
                   k6 = c011 - c010 - c001 + c000;
      const double k7 = c111 - c110 - c101 - c011 + c100 + c010 + c001 - c000;
      const double uv0 = u * v, uv1 = u * dv + v * du, uv2 = du * dv;
      const double uw0 = u * w, uw1 = u * dw + w * du, uw2 = du * dw;
      const double vw0 = v * w, vw1 = v * dw + w * dv, vw2 = dv * dw;
      const double uvw0 = uv0 * w, uvw1 = uv1 * w + uv0 * dw, uvw2 = uv2 * w + uv1 * dw, uvw3 = uv2 * dw;
      poly[0] = c000 + k1 * u + k2 * v + k3 * w + k4 * uv0 + k5 * uw0 + k6 * vw0 + k7 * uvw0;
      poly[1] = k1 * du + k2 * dv + k3 * dw + k4 * uv1 + k5 * uw1 + k6 * vw1 + k7 * uvw1;
      poly[2] = k4 * uv2 + k5 * uw2 + k6 * vw2 + k7 * uvw2;
      poly[3] = k7 * uvw3;
    }
  };

  // Calls visit(cell) for each cell the ray s + t e, t in [0, tEnd] ∩ the
  // box, passes through, in order, until visit returns true. An Amanatides-
  // Woo walk in index space; the parameter stays the window distance.
  template <typename Visit>
  void walk(const Vec3d& s, const Vec3d& e, double tEnd, Visit&& visit) const {
    double o[3], d[3];
    double tlo = 0.0, thi = tEnd;
    for (int a = 0; a < 3; ++a) {
      o[a] = s[a] * ipw_[a];
      d[a] = e[a] * ipw_[a];
      const double top = double(n_[a] - 1);
      if (d[a] == 0.0) {
        if (o[a] < 0.0 || o[a] > top) return;
        continue;
      }
      double ta = (0.0 - o[a]) / d[a], tb = (top - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      tlo = std::max(tlo, ta);
      thi = std::min(thi, tb);
    }
    if (!(tlo <= thi)) return;
    long cell[3], step[3];
    double tMax[3], tDelta[3];
    for (int a = 0; a < 3; ++a) {
      cell[a] = std::clamp(long(std::floor(o[a] + d[a] * tlo)), 0L, long(n_[a]) - 2);
      step[a] = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
      tMax[a] = d[a] > 0   ? (double(cell[a] + 1) - o[a]) / d[a]
                : d[a] < 0 ? (double(cell[a]) - o[a]) / d[a]
                           : std::numeric_limits<double>::infinity();
      tDelta[a] = d[a] != 0 ? 1.0 / std::abs(d[a]) : 0.0;
    }
    Cell c;
    c.sy = stride_[1];
    c.sz = stride_[2];
    c.du = d[0];
    c.dv = d[1];
    c.dw = d[2];
    double ta = tlo;
    for (;;) {
      const double tb = std::min({tMax[0], tMax[1], tMax[2], thi});
      if (tb > ta || (tb == ta && ta == thi)) {
        c.p = data_ + size_t(cell[0]) + stride_[1] * size_t(cell[1]) + stride_[2] * size_t(cell[2]);
        c.ta = ta;
        c.tb = tb;
        c.u = o[0] + d[0] * ta - double(cell[0]);
        c.v = o[1] + d[1] * ta - double(cell[1]);
        c.w = o[2] + d[2] * ta - double(cell[2]);
        const float* p = c.p;
        const size_t sy = c.sy, sz = c.sz;
        c.lo = std::min({p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]});
        c.hi = std::max({p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]});
        if (visit(static_cast<const Cell&>(c))) return;
      }
      if (tb >= thi) return;
      const int a = tMax[0] <= tMax[1] ? (tMax[0] <= tMax[2] ? 0 : 2) : (tMax[1] <= tMax[2] ? 1 : 2);
      cell[a] += step[a];
      if (cell[a] < 0 || cell[a] > long(n_[a]) - 2) return;
      tMax[a] += tDelta[a];
      ta = std::max(ta, tb);
    }
  }

  // Roots of the cubic's derivative, solved stably; returns their number.
  static int criticalPoints(const double c[4], double roots[2]) {
    const double A = 3.0 * c[3], B = 2.0 * c[2], C = c[1];
    int nr = 0;
    if (A == 0.0) {
      if (B != 0.0) roots[nr++] = -C / B;
    } else {
      const double disc = B * B - 4.0 * A * C;
      if (disc >= 0.0) {
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        roots[nr++] = q / A;
        if (q != 0.0) roots[nr++] = C / q;
      }
    }
    return nr;
  }

  // Range of the cubic over [lo, hi]: its ends and critical points.
  static void cubicRange(const double c[4], double lo, double hi, double& mn, double& mx) {
    auto f = [&](double x) { return ((c[3] * x + c[2]) * x + c[1]) * x + c[0]; };
    mn = mx = f(lo);
    const double fh = f(hi);
    mn = std::min(mn, fh);
    mx = std::max(mx, fh);
    double roots[2];
    const int nr = criticalPoints(c, roots);
    for (int r = 0; r < nr; ++r)
      if (roots[r] > lo && roots[r] < hi) {
        const double fr = f(roots[r]);
        mn = std::min(mn, fr);
        mx = std::max(mx, fr);
      }
  }

  const float* data_;
  const std::vector<double>& iso_;
  Vec3d ipw_;
  size_t n_[3] = {0, 0, 0};
  size_t stride_[3] = {0, 0, 0};
  bool walkable_ = true;
};

// The particle's own iso-value (the one nearest the value at p) and its
// surface point: along the gradient line through p (Volume::gradient),
// within half a voxel either way, the nearest crossing of that iso-value,
// just outside it (value < iso). Found exactly by the walk, so thin sheets
// and specks count. Without such a crossing (the particle is farther from
// its surface, or on a plateau of voxels exactly at the iso-value, which
// count as inside), s = p and -1: no own iso-value.
constexpr double kSurfaceReachVoxels = 0.5;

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

}  // namespace

std::vector<Vec3f> IsoSurfaceTruth::rayOrigins(const std::vector<Vec3f>& position, int threads) const {
  std::vector<Vec3f> out(position.size());
  const TrilinearField field(*volume_, iso_);
  const double voxel = volume_->meanVoxelInWindow();
  parallelFor(position.size(), resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      Vec3d s(position[i]);
      if (field.walkable()) surfacePoint(*volume_, field, iso_, Vec3d(position[i]), voxel, s);
      out[i] = Vec3f(s);
    }
  });
  return out;
}

std::vector<uint8_t> IsoSurfaceTruth::visible(const std::vector<Vec3f>& position,
                                              const std::vector<uint8_t>& candidate, const Camera& cam,
                                              double tolerance, int threads) const {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    badInput("ray-cast visibility truth: tolerance must be a non-negative number of window units");
  TruthRays rays = defaultTruthRays(*volume_);
  rays.tolerance = tolerance;
  return visible(position, candidate, cam, rays, threads);
}

std::vector<uint8_t> IsoSurfaceTruth::visible(const std::vector<Vec3f>& position,
                                              const std::vector<uint8_t>& candidate, const Camera& cam,
                                              const TruthRays& rays, int threads) const {
  if (candidate.size() != position.size())
    internalError("ray-cast visibility truth: " + std::to_string(candidate.size()) + " candidate flags for " +
                  std::to_string(position.size()) + " particles");
  auto check = [](double x, const char* what, bool infinite) {
    if (!(x >= 0.0) || (!infinite && !std::isfinite(x)))
      badInput(std::string("ray-cast visibility truth: ") + what + " must be a non-negative number of window units");
  };
  check(rays.tolerance, "tolerance", false);
  check(rays.nearField, "near-field length", true);
  check(rays.overlap, "near-field overlap", false);
  const size_t n = position.size();
  std::vector<uint8_t> out(n, 0);
  const bool perspective = cam.perspective();
  const double inf = std::numeric_limits<double>::infinity();
  const TrilinearField field(*volume_, iso_);
  const bool hybrid = rays.nearField > 0.0 && field.walkable();
  const double voxel = volume_->meanVoxelInWindow();
  RTCScene scene = rt_->scene;
  parallelFor(n, resolveThreads(threads), [&](size_t b, size_t e) {
    // Denormals slow traversal down badly (Embree's performance notes); the
    // caller's floating-point mode is restored afterwards.
#if defined(__SSE__)
    const unsigned int csr = _mm_getcsr();
    _mm_setcsr(csr | 0x8040);  // flush-to-zero | denormals-are-zero
#endif
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    std::vector<uint8_t> scratch(iso_.size() + 1);
    for (size_t i = b; i < e; ++i) {
      if (!candidate[i]) continue;
      Vec3d p(position[i]);
      double meshStart = rays.tolerance;
      if (hybrid) {
        Vec3d s;
        const int own = surfacePoint(*volume_, field, iso_, p, voxel, s);
        p = s;
        const Vec3d dir = cam.toEye(p);
        const double far = perspective ? (cam.eye() - p).length() : inf;
        if (field.hidden(p, dir, std::min(rays.nearField, far), own, rays.tolerance, scratch.data())) continue;
        meshStart = std::max(rays.nearField - rays.overlap, rays.tolerance);
      }
      const Vec3d dir = cam.toEye(p);
      const double far = perspective ? (cam.eye() - p).length() : inf;
      // With no mesh ray left (the near field reached the eye, or is
      // unbounded: it ended where the ray leaves the box), it is seen.
      if (far <= meshStart || meshStart == inf) {
        out[i] = 1;
        continue;
      }
      RTCRay ray;
      ray.org_x = float(p[0]);
      ray.org_y = float(p[1]);
      ray.org_z = float(p[2]);
      ray.dir_x = float(dir[0]);
      ray.dir_y = float(dir[1]);
      ray.dir_z = float(dir[2]);
      ray.tnear = float(meshStart);
      ray.tfar = float(far);
      ray.time = 0.0f;
      ray.mask = UINT32_MAX;
      ray.id = 0;
      ray.flags = 0;
      rtcOccluded1(scene, &ctx, &ray);
      // Embree marks an occluded ray by setting tfar to -inf.
      out[i] = ray.tfar >= 0.0f ? 1 : 0;
    }
#if defined(__SSE__)
    _mm_setcsr(csr);
#endif
  });
  rt_->check("casting visibility rays");
  return out;
}

double defaultTruthTolerance(const Volume& v) { return kTruthToleranceVoxels * v.meanVoxelInWindow(); }

TruthRays defaultTruthRays(const Volume& v) {
  const double voxel = v.meanVoxelInWindow();
  return TruthRays{kTruthToleranceVoxels * voxel, kTruthNearFieldVoxels * voxel, kTruthOverlapVoxels * voxel};
}

}  // namespace vf
