#include "view/ray_truth.h"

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
#include "core/session.h"
#include "volume/volume_grid.h"

namespace vf {

// The session's Embree device (one per session, as OpenCL devices are).
// Embree reports errors through a C callback; throwing out of it would unwind
// through Embree's frames, so it only records the first one and check()
// throws on our side of the call.
struct EmbreeDevice {
  std::mutex mutex;
  RTCDevice device = nullptr;
  std::string error;

  static void onError(void* self, RTCError code, const char* message) {
    auto* e = static_cast<EmbreeDevice*>(self);
    std::lock_guard<std::mutex> lock(e->mutex);
    if (!e->error.empty()) return;
    std::ostringstream o;
    o << "Embree error " << int(code) << ": " << (message ? message : "(no message)");
    e->error = o.str();
  }
  RTCDevice get() {
    std::lock_guard<std::mutex> lock(mutex);
    if (!device) {
      device = rtcNewDevice(nullptr);
      if (!device)
        internalError("ray-cast visibility truth: Embree device creation failed (error " +
                      std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
      rtcSetDeviceErrorFunction(device, &EmbreeDevice::onError, this);
    }
    return device;
  }
  // Throws the first error recorded since the last check, and forgets it.
  void check(const char* during) {
    std::lock_guard<std::mutex> lock(mutex);
    if (error.empty()) return;
    const std::string e = std::move(error);
    error.clear();
    internalError(std::string("ray-cast visibility truth, ") + during + ": " + e);
  }
  ~EmbreeDevice() {
    if (device) rtcReleaseDevice(device);
  }
};

struct IsoSurfaceTruth::Embree {
  EmbreeDevice* device = nullptr;  // the session's
  RTCScene scene = nullptr;
  void check(const char* during) { device->check(during); }
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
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

IsoSurfaceTruth::IsoSurfaceTruth(Session& session, const Volume& v, const std::vector<double>& isoNormalised,
                                 int threads)
    : rt_(std::make_unique<Embree>()), volume_(&v), iso_(isoNormalised) {
  rt_->device = &session.resource<EmbreeDevice>();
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
  RTCDevice device = rt_->device->get();
  rt_->scene = rtcNewScene(device);
  // Robust mode keeps rays through the shared edge of two triangles from
  // slipping between them, which would show a particle behind a closed
  // surface (still not perfectly watertight: Embree issue #387; no leak in
  // the tests' tens of thousands of rays through closed spheres).
  rtcSetSceneFlags(rt_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rt_->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (triangles_ > 0) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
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
        const bool hidden = nearFieldWalk(*volume_, field, iso_, p, cam, rays.nearField, rays.tolerance, scratch.data(), s);
        p = s;
        if (hidden) continue;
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

std::vector<IsoSurfaceTruth::PrimaryHit> IsoSurfaceTruth::primaryHits(const Camera& cam, int width, int height,
                                                                      double pixel,
                                                                      const std::function<bool(const Vec3d&)>& keep,
                                                                      int threads) const {
  if (width < 0 || height < 0 || !(pixel > 0.0) || !std::isfinite(pixel))
    internalError("primary rays: a " + std::to_string(width) + "x" + std::to_string(height) + " raster of pixel " +
                  std::to_string(pixel));
  std::vector<PrimaryHit> out(size_t(width) * size_t(height));
  const bool perspective = cam.perspective();
  // The eye's distance from the target: what Camera::project divides by
  // (reframe moves both, so it stays the framing distance).
  const double distance = (cam.eye() - cam.target()).length();
  const Vec3d eye = cam.eye(), forward = cam.forward(), right = cam.right(), up = cam.up();
  const double scale = cam.scale(), w2 = 0.5 * cam.pageWidth(), h2 = 0.5 * cam.pageHeight();
  // A refused hit is stepped over by this much: far below a voxel, far
  // above float rounding at window scale.
  const double step = 1e-3 * volume_->meanVoxelInWindow(), halfVoxel = 0.5 * volume_->meanVoxelInWindow();
  const Vec3d extent = volume_->windowExtent();
  RTCScene scene = rt_->scene;
  parallelFor(size_t(height), resolveThreads(threads), [&](size_t b, size_t e) {
#if defined(__SSE__)
    const unsigned int csr = _mm_getcsr();
    _mm_setcsr(csr | 0x8040);  // as in visible(): no denormals in traversal
#endif
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t v = b; v < e; ++v)
      for (size_t u = 0; u < size_t(width); ++u) {
        const double a = ((double(u) + 0.5) * pixel - w2) / scale, c = (h2 - (double(v) + 0.5) * pixel) / scale;
        Vec3d org = eye, dir = forward;
        if (perspective) {
          dir = forward * distance + right * a + up * c;
          dir.normalize();
        } else {
          org = eye + right * a + up * c;
        }
        const double depthPerT = dir.dot(forward);
        PrimaryHit& hit = out[v * size_t(width) + u];
        double tnear = 0.0;
        // Where the ray enters the data's box. The mesh is open where
        // material reaches the box (no caps, as the flies have none), so a
        // ray entering in material would look into the object's inside; the
        // box's face stops it instead, as a refused hit: what a cut face is.
        double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
        bool parallelOutside = false;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(dir[k]) < 1e-15) {
            parallelOutside |= org[k] < 0.0 || org[k] > extent[k];
            continue;
          }
          double ta = (0.0 - org[k]) / dir[k], tb = (extent[k] - org[k]) / dir[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (parallelOutside || t0 > t1) continue;  // misses the box: nothing to hit
        {
          const Vec3d in = org + dir * (t0 + halfVoxel);
          bool material = false;
          for (double iso : iso_) material |= double(volume_->value(in)) >= iso;
          if (material && (!keep || keep(in))) {
            hit.refusedDepth = float(t0 * depthPerT);
            continue;
          }
        }
        // A refused hit lets the ray go on; a bound on how often keeps a
        // ray grazing a refused sheet from looping.
        for (int tries = 0; tries < 256; ++tries) {
          RTCRayHit rh;
          rh.ray.org_x = float(org[0]);
          rh.ray.org_y = float(org[1]);
          rh.ray.org_z = float(org[2]);
          rh.ray.dir_x = float(dir[0]);
          rh.ray.dir_y = float(dir[1]);
          rh.ray.dir_z = float(dir[2]);
          rh.ray.tnear = float(tnear);
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.ray.time = 0.0f;
          rh.ray.mask = UINT32_MAX;
          rh.ray.id = 0;
          rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &ctx, &rh);
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
          const double t = double(rh.ray.tfar);
          const Vec3d p = org + dir * t;
          if (keep && !keep(p)) {
            if (!std::isfinite(hit.refusedDepth)) hit.refusedDepth = float(t * depthPerT);
            tnear = t + step;
            continue;
          }
          hit.depth = float(t * depthPerT);
          Vec3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
          const double len = n.length();
          if (len > 0.0) hit.normal = Vec3f(n / len);
          break;
        }
      }
#if defined(__SSE__)
    _mm_setcsr(csr);
#endif
  });
  rt_->check("casting primary rays");
  return out;
}

double defaultTruthTolerance(const Volume& v) { return kTruthToleranceVoxels * v.meanVoxelInWindow(); }

TruthRays defaultTruthRays(const Volume& v) {
  const double voxel = v.meanVoxelInWindow();
  return TruthRays{kTruthToleranceVoxels * voxel, kTruthNearFieldVoxels * voxel, kTruthOverlapVoxels * voxel};
}

}  // namespace vf
