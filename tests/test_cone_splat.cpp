// Cone splatting (thesis 5.1): analytic spheres whose visible particles are
// known exactly, so the ID buffer is checked against ray-sphere truth rather
// than against itself; plus the cone geometry of eqs 5.1–5.4, peeling,
// thread-count independence and the user errors.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "view/camera.h"
#include "test_support.h"
#include "view/cone_splat.h"

using namespace vf;

namespace {

struct Cloud {
  std::vector<Vec3f> position, normal;
  double spacing = 0.0;  // about the distance between neighbours
};

// Even points on a sphere (Fibonacci lattice) with outward normals.
Cloud sphere(size_t n, const Vec3d& centre, double radius) {
  Cloud c;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * double(i) + 1.0) / double(n);
    const double rho = std::sqrt(1.0 - z * z), phi = golden * double(i);
    const Vec3d dir(rho * std::cos(phi), rho * std::sin(phi), z);
    c.position.push_back(Vec3f(centre + dir * radius));
    c.normal.push_back(Vec3f(dir));
  }
  c.spacing = std::sqrt(4.0 * M_PI * radius * radius / double(n));
  return c;
}

Camera camera(double azimuth = 0.0, double elevation = 0.0, bool perspective = false, double distance = 0.0) {
  CameraSettings s;
  s.azimuthDeg = azimuth;
  s.elevationDeg = elevation;
  s.perspective = perspective;
  s.distance = distance;
  return Camera(s, Vec3d(1, 1, 1), 425.2, 425.2);
}

// Window units per ID-buffer pixel for a 1024-pixel orthographic buffer.
double pixelSize() { return camera().pageWidth() / (1024.0 * camera().scale()); }

// A lattice about `pixels` buffer pixels apart. A pixel names one particle,
// and near a silhouette the particles crowd together on screen by 1/(n·e),
// so an ID buffer resolves a surface only when its particles sit a few
// pixels apart; the tests use that regime.
Cloud sphereAt(double pixels, const Vec3d& centre, double radius) {
  const double spacing = pixels * pixelSize();
  return sphere(size_t(4.0 * M_PI * radius * radius / (spacing * spacing)), centre, radius);
}

SplatSet set(const Cloud& c, double radius, double length, int triangles = 8) {
  SplatSet s;
  s.position = &c.position;
  s.normal = &c.normal;
  s.cone.radius = radius;
  s.cone.length = length;
  s.cone.triangles = triangles;
  return s;
}

// Radius one spacing closes the surface; length two tilts each cone steeply
// into depth, so near a silhouette a neighbour's cone rarely covers a
// particle's apex pixel in front of it.
SplatSet defaultSet(const Cloud& c) { return set(c, c.spacing, 2.0 * c.spacing); }

bool frontFacing(const Cloud& c, size_t i, const Camera& cam) {
  return Vec3d(c.normal[i]).dot(cam.toEye(Vec3d(c.position[i]))) > 0.0;
}

// Is p hidden from the eye (direction e) by the sphere (centre, radius)?
bool sphereHides(const Vec3d& p, const Vec3d& e, const Vec3d& centre, double radius) {
  const Vec3d d = p - centre;
  const double b = d.dot(e), c = d.dot(d) - radius * radius;
  if (c <= 0.0) return true;
  const double disc = b * b - c;
  return disc > 0.0 && -b + std::sqrt(disc) > 0.0;
}

Vec3d perpendicularTo(const Vec3d& n) {
  Vec3d u = n.cross(std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0));
  u.normalize();
  return u;
}

double fraction(size_t part, size_t whole) { return whole ? double(part) / double(whole) : 0.0; }

}  // namespace

TEST(ConeSplat, SingleSphereOrthographic) {
  const Cloud c = sphereAt(6, Vec3d(0.5), 0.35);
  const Camera cam = camera(30, 20);
  SplatOptions opt;
  const auto labels = splatVisibility({defaultSet(c)}, cam, opt);
  ASSERT_EQ(labels.size(), 1u);
  ASSERT_EQ(labels[0].size(), c.position.size());
  size_t front = 0, seen = 0;
  for (size_t i = 0; i < c.position.size(); ++i) {
    if (!frontFacing(c, i, cam)) {
      EXPECT_EQ(labels[0][i], kNotDrawn) << i;
      continue;
    }
    ++front;
    EXPECT_TRUE(labels[0][i] == 1 || labels[0][i] == kOccludedDeeper) << i;
    seen += labels[0][i] == 1;
  }
  EXPECT_GT(fraction(seen, front), 0.97) << seen << " of " << front;
}

TEST(ConeSplat, InnerSphereHiddenAndPeeled) {
  const Cloud outer = sphereAt(4, Vec3d(0.5), 0.35), inner = sphereAt(4, Vec3d(0.5), 0.2);
  const std::vector<SplatSet> sets{defaultSet(outer), defaultSet(inner)};
  for (auto view : {std::array<double, 2>{0, 30}, {90, 30}, {200, 30}}) {
    const Camera cam = camera(view[0], view[1]);
    SplatOptions opt;
    opt.threads = 2;
    auto labels = splatVisibility(sets, cam, opt);
    size_t innerSeen = 0;
    for (uint8_t l : labels[1]) innerSeen += l == 1;
    EXPECT_EQ(innerSeen, 0u) << "azimuth " << view[0];

    opt.layers = 2;
    labels = splatVisibility(sets, cam, opt);
    size_t outerFront = 0, outerFirst = 0, innerFront = 0, innerSecond = 0;
    for (size_t i = 0; i < outer.position.size(); ++i)
      if (frontFacing(outer, i, cam)) {
        ++outerFront;
        outerFirst += labels[0][i] == 1;
      }
    for (size_t i = 0; i < inner.position.size(); ++i)
      if (frontFacing(inner, i, cam)) {
        ++innerFront;
        innerSecond += labels[1][i] == 2;
        EXPECT_NE(labels[1][i], 1) << i;
      }
    EXPECT_GT(fraction(outerFirst, outerFront), 0.95) << "azimuth " << view[0];
    EXPECT_GT(fraction(innerSecond, innerFront), 0.9) << "azimuth " << view[0];
  }
}

TEST(ConeSplat, PartialOcclusionMatchesRayCast) {
  // From azimuth 0 the eye looks along +y, so the smaller sphere at lower y
  // hides part of the larger one behind it.
  const Vec3d frontCentre(0.42, 0.35, 0.45), backCentre(0.56, 0.7, 0.52);
  const double frontRadius = 0.13, backRadius = 0.2;
  const Cloud front = sphereAt(5, frontCentre, frontRadius), back = sphereAt(5, backCentre, backRadius);
  for (auto view : {std::array<double, 2>{0, 0}, {15, -10}}) {
    const Camera cam = camera(view[0], view[1]);
    SplatOptions opt;
    const auto labels =
        splatVisibility({defaultSet(front), defaultSet(back)}, cam, opt);
    size_t truth = 0, found = 0, both = 0, occluded = 0;
    for (size_t i = 0; i < back.position.size(); ++i) {
      if (!frontFacing(back, i, cam)) continue;
      const bool hidden = sphereHides(Vec3d(back.position[i]), cam.toEye(Vec3d(back.position[i])), frontCentre,
                                        frontRadius);
      occluded += hidden;
      const bool visible = !hidden, got = labels[1][i] == 1;
      truth += visible;
      found += got;
      both += visible && got;
    }
    EXPECT_GT(occluded, truth / 10) << "the scene should hide a good part of the back sphere";
    EXPECT_GE(fraction(both, found), 0.95) << "precision, azimuth " << view[0];
    EXPECT_GE(fraction(both, truth), 0.95) << "recall, azimuth " << view[0];
    // Nothing hides the front sphere.
    size_t frontFacingCount = 0, frontSeen = 0;
    for (size_t i = 0; i < front.position.size(); ++i)
      if (frontFacing(front, i, cam)) {
        ++frontFacingCount;
        frontSeen += labels[0][i] == 1;
      }
    EXPECT_GT(fraction(frontSeen, frontFacingCount), 0.95);
  }
}

TEST(ConeSplat, SameResultForAnyThreadCount) {
  const Cloud a = sphere(30000, Vec3d(0.5), 0.35), b = sphere(8000, Vec3d(0.45, 0.5, 0.55), 0.15);
  const std::vector<SplatSet> sets{set(a, a.spacing, 2 * a.spacing), set(b, b.spacing, b.spacing, 5)};
  for (bool perspective : {false, true}) {
    const Camera cam = camera(40, 25, perspective);
    SplatOptions opt;
    opt.width = 700;
    opt.height = 500;
    opt.layers = 3;
    opt.threads = 1;
    const auto labels1 = splatVisibility(sets, cam, opt);
    const IdBuffer buf1 = rasteriseCones(sets, nullptr, cam, opt);
    for (int threads : {2, 3}) {
      opt.threads = threads;
      EXPECT_EQ(splatVisibility(sets, cam, opt), labels1) << threads << " threads";
      const IdBuffer buf = rasteriseCones(sets, nullptr, cam, opt);
      EXPECT_EQ(buf.id, buf1.id) << threads << " threads";
      EXPECT_EQ(std::memcmp(buf.depth.data(), buf1.depth.data(), buf.depth.size() * sizeof(float)), 0);
    }
    // The buffer's ids are exactly the first layer.
    std::vector<uint8_t> inBuffer(a.position.size() + b.position.size(), 0);
    for (uint32_t id : buf1.id)
      if (id != kNoId) inBuffer[id] = 1;
    for (size_t i = 0; i < a.position.size(); ++i) EXPECT_EQ(inBuffer[i] != 0, labels1[0][i] == 1) << i;
    for (size_t i = 0; i < b.position.size(); ++i)
      EXPECT_EQ(inBuffer[a.position.size() + i] != 0, labels1[1][i] == 1) << i;
  }
}

TEST(ConeSplat, TiesGoToTheSmallerId) {
  // Two copies of one set draw identical cones at identical depths.
  const Cloud a = sphereAt(3, Vec3d(0.5), 0.3);
  for (int threads : {1, 3}) {
    SplatOptions opt;
    opt.threads = threads;
    const IdBuffer buf = rasteriseCones({defaultSet(a), defaultSet(a)}, nullptr, camera(20, 10), opt);
    size_t drawn = 0;
    for (uint32_t id : buf.id)
      if (id != kNoId) {
        ++drawn;
        EXPECT_LT(id, a.position.size());
      }
    EXPECT_GT(drawn, 1000u);
  }
}

TEST(ConeSplat, IncludeMaskPeelsLikeTheSecondPass) {
  const Cloud outer = sphereAt(4, Vec3d(0.5), 0.35), inner = sphereAt(4, Vec3d(0.5), 0.2);
  const std::vector<SplatSet> sets{defaultSet(outer), defaultSet(inner)};
  const Camera cam = camera(10, 10);
  SplatOptions opt;
  opt.layers = 2;
  const auto labels = splatVisibility(sets, cam, opt);
  std::vector<std::vector<uint8_t>> include(2);
  for (size_t s = 0; s < 2; ++s)
    for (uint8_t l : labels[s]) include[s].push_back(l != 1);
  const IdBuffer buf = rasteriseCones(sets, &include, cam, opt);
  std::vector<uint8_t> second(outer.position.size() + inner.position.size(), 0);
  for (uint32_t id : buf.id)
    if (id != kNoId) second[id] = 1;
  for (size_t s = 0, g = 0; s < 2; ++s)
    for (size_t i = 0; i < labels[s].size(); ++i, ++g) EXPECT_EQ(second[g] != 0, labels[s][i] == 2) << s << " " << i;
}

TEST(ConeSplat, ApexPixelMatchesCamera) {
  // Cones far smaller than a pixel cover no pixel centre; each must still
  // claim the pixel holding its apex, where Camera::project puts it.
  Cloud c;
  for (int i = 0; i < 50; ++i) {
    const double t = double(i) / 50.0;
    c.position.push_back(Vec3f(0.1 + 0.8 * t, 0.5 + 0.3 * std::sin(7 * t), 0.5 + 0.3 * std::cos(5 * t)));
    c.normal.push_back(Vec3f(0.3f, -1.0f, 0.2f).unit());
  }
  for (bool perspective : {false, true}) {
    const Camera cam = camera(12, 8, perspective);
    SplatOptions opt;
    opt.width = 800;
    opt.height = 600;
    const IdBuffer buf = rasteriseCones({set(c, 1e-6, 1e-6)}, nullptr, cam, opt);
    for (size_t i = 0; i < c.position.size(); ++i) {
      const auto pr = cam.project(Vec3d(c.position[i]));
      const double sx = pr.x * opt.width / cam.pageWidth(), sy = pr.y * opt.height / cam.pageHeight();
      // Skip points within float rounding of a pixel border.
      if (std::abs(sx - std::round(sx)) < 1e-3 || std::abs(sy - std::round(sy)) < 1e-3) continue;
      ASSERT_TRUE(sx >= 0 && sy >= 0 && sx < opt.width && sy < opt.height) << sx << " " << sy << " persp " << perspective << " p " << c.position[i] << " page " << pr.x << "," << pr.y << " scale " << cam.scale();
      const size_t at = size_t(std::floor(sy)) * size_t(opt.width) + size_t(std::floor(sx));
      EXPECT_EQ(buf.id[at], uint32_t(i)) << "particle " << i << (perspective ? " perspective" : "");
      EXPECT_NEAR(buf.depth[at], pr.depth, 1e-5);
    }
    size_t drawn = 0;
    for (uint32_t id : buf.id) drawn += id != kNoId;
    EXPECT_EQ(drawn, c.position.size());
  }
}

TEST(ConeSplat, Perspective) {
  const Cloud c = sphereAt(5, Vec3d(0.5), 0.35);
  const Camera cam = camera(60, 30, true);
  SplatOptions opt;
  opt.threads = 2;
  const auto labels = splatVisibility({defaultSet(c)}, cam, opt);
  size_t front = 0, seen = 0, ortho = 0;
  for (size_t i = 0; i < c.position.size(); ++i) {
    const bool ff = frontFacing(c, i, cam);
    ortho += Vec3d(c.normal[i]).dot(-cam.forward()) > 0.0;
    if (!ff) {
      EXPECT_EQ(labels[0][i], kNotDrawn) << i;
      continue;
    }
    ++front;
    seen += labels[0][i] == 1;
  }
  // A perspective eye sees less than the half sphere an orthographic one does.
  EXPECT_LT(front, ortho);
  EXPECT_GT(fraction(seen, front), 0.95) << seen << " of " << front;
}

TEST(ConeSplat, EyeInsideDataIsBadInput) {
  const Cloud c = sphere(2000, Vec3d(0.5), 0.35);
  SplatOptions opt;
  test::expectBadInput([&] { splatVisibility({defaultSet(c)}, camera(0, 0, true, 0.2), opt); },
                       {"eye is inside the data", "lies behind the eye", "distance"});
  // Outside the sphere it works.
  EXPECT_NO_THROW(splatVisibility({defaultSet(c)}, camera(0, 0, true, 0.6), opt));
}

TEST(ConeSplat, BadInputs) {
  const Cloud c = sphere(100, Vec3d(0.5), 0.35);
  const Camera cam = camera();
  const std::vector<SplatSet> good{set(c, 0.01, 0.01)};
  auto opts = [](int w, int h, int layers = 1) {
    SplatOptions o;
    o.width = w;
    o.height = h;
    o.layers = layers;
    return o;
  };
  test::expectBadInput([&] { splatVisibility(good, cam, opts(0, 0)); }, {"ID buffer size must be", "0x0"});
  test::expectBadInput([&] { splatVisibility(good, cam, opts(100, 20000)); }, {"ID buffer size must be"});
  test::expectBadInput([&] { rasteriseCones(good, nullptr, cam, opts(-1, 10)); }, {"ID buffer size must be"});
  test::expectBadInput([&] { splatVisibility(good, cam, opts(64, 64, 0)); }, {"layers must be 1..254"});
  test::expectBadInput([&] { splatVisibility(good, cam, opts(64, 64, 255)); }, {"layers must be 1..254"});
  test::expectBadInput([&] { splatVisibility({set(c, 0.0, 0.01)}, cam, opts(64, 64)); }, {"cone radius must be > 0"});
  test::expectBadInput([&] { splatVisibility({set(c, 0.01, -1)}, cam, opts(64, 64)); }, {"cone length"});
  test::expectBadInput([&] { splatVisibility({set(c, 0.01, 0.01, 2)}, cam, opts(64, 64)); },
                       {"cone triangles must be 3..64", "got 2"});
  test::expectBadInput([&] { splatVisibility({good[0], set(c, 0.01, 0.01, 65)}, cam, opts(64, 64)); },
                       {"splat set 1", "cone triangles"});
  Cloud odd = c;
  odd.normal.pop_back();
  test::expectBadInput([&] { splatVisibility({set(odd, 0.01, 0.01)}, cam, opts(64, 64)); },
                       {"100 positions but 99 normals"});
  std::vector<std::vector<uint8_t>> include{std::vector<uint8_t>(3, 1)};
  test::expectBadInput([&] { rasteriseCones(good, &include, cam, opts(64, 64)); }, {"include"});
  // No sets, or empty ones, are fine.
  EXPECT_TRUE(splatVisibility({}, cam, opts(8, 8)).empty());
  const Cloud none;
  EXPECT_EQ(splatVisibility({set(none, 0.01, 0.0)}, cam, opts(8, 8)), std::vector<std::vector<uint8_t>>(1));
}

TEST(ConeSplat, ConeBaseMatchesDiscProjection) {
  const Vec3d p(0.3, 0.4, 0.5);
  const ConeShape shape{0.02, 0.015, 16};
  std::vector<Vec3d> base;
  for (const Vec3d& nRaw : {Vec3d(0.2, -0.9, 0.3), Vec3d(0.9, -0.2, -0.1), Vec3d(0, -1, 0)}) {
    const Vec3d n = nRaw.unit(), e(0, -1, 0);
    const double c = n.dot(e);
    coneBase(p, n, e, shape, base);
    ASSERT_EQ(base.size(), 16u);
    // The ellipse's axes (eqs 5.1, 5.2); any in-plane pair when n ∥ e.
    Vec3d a = n.cross(e);
    if (a.length() < 1e-9) a = Vec3d(1, 0, 0);
    a.normalize();
    const Vec3d b = e.cross(a);
    double maxA = 0, maxB = 0;
    for (const Vec3d& q : base) {
      const Vec3d d = q - p;
      EXPECT_NEAR(d.dot(-e), shape.length, 1e-12);
      const Vec3d inPlane = d + e * shape.length;
      const double u = inPlane.dot(a) / shape.radius, v = inPlane.dot(b) / (shape.radius * c);
      EXPECT_NEAR(u * u + v * v, 1.0, 1e-9);
      maxA = std::max(maxA, std::abs(inPlane.dot(a)));
      maxB = std::max(maxB, std::abs(inPlane.dot(b)));
    }
    // Eq. 5.3: semi-axes r and r·(n·e) (θ steps of π/8 hit both extremes).
    EXPECT_NEAR(maxA, shape.radius, 1e-12);
    EXPECT_NEAR(maxB, shape.radius * c, 1e-12);
    // The same ellipse is the projection along e of the particle's disc.
    Vec3d du = perpendicularTo(n);
    const Vec3d dv = n.cross(du);
    for (int j = 0; j < 12; ++j) {
      const double t = 2 * M_PI * j / 12.0;
      const Vec3d onDisc = (du * std::cos(t) + dv * std::sin(t)) * shape.radius;
      const Vec3d proj = onDisc - e * onDisc.dot(e);
      const double u = proj.dot(a) / shape.radius, v = proj.dot(b) / (shape.radius * c);
      EXPECT_NEAR(u * u + v * v, 1.0, 1e-9);
    }
  }
}

// Not a check: times a million particles at 1024². Run with
// --gtest_also_run_disabled_tests --gtest_filter='ConeSplat*Timing*'.
TEST(ConeSplat, DISABLED_TimingMillion) {
  const Cloud outer = sphere(800000, Vec3d(0.5), 0.35), inner = sphere(200000, Vec3d(0.5), 0.2);
  const std::vector<SplatSet> sets{defaultSet(outer), defaultSet(inner)};
  for (bool perspective : {false, true})
    for (int threads : {1, 2}) {
      const Camera cam = camera(30, 20, perspective);
      SplatOptions opt;
      opt.threads = threads;
      std::vector<double> times;
      size_t seen = 0;
      for (int run = 0; run < 5; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto labels = splatVisibility(sets, cam, opt);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        seen = 0;
        for (const auto& l : labels)
          for (uint8_t v : l) seen += v == 1;
      }
      std::sort(times.begin(), times.end());
      std::printf("%s, %d thread(s): median %.3f s (min %.3f), %zu visible of 1M\n",
                  perspective ? "perspective" : "orthographic", threads, times[2], times[0], seen);
    }
}
