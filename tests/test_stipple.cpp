// Stipple shading and lighting: each equation of thesis 5.2 on its own
// (stipple_shading.h, Lighting::diffuse, resolveLighting), then the
// visualisers (Stipple, StippleScaled, StippleDensity, Dots, Hide) on a swarm
// built by hand in front of an orthographic camera, so the light L of every
// fly is known and the exact set of dots each one draws can be checked.
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/session.h"
#include "core/params.h"
#include "particles/swarm.h"
#include "test_support.h"
#include "view/view.h"
#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/visualiser.h"
#include "volume/phantom.h"
#include "volume/volume.h"

using namespace vf;

namespace {

const double kSqrt3Over2Pi = std::sqrt(3.0) / (2.0 * M_PI);

// ---------------------------------------------------------------------------
// A fixed swarm in front of the default camera. The sphere phantom's window
// is the unit cube and its patient frame is the identity, so azimuth 0,
// elevation 0 looks along +y from -y: the eye direction is e = (0, -1, 0)
// for every fly. A fly with normal (sqrt(1 - L²), -L, 0) is lit exactly L by
// the default light at the eye; with (sqrt(1 - L²), +L, 0) it faces away.

const Volume& unitVolume() {
  static const Volume v(makePhantom(PhantomShape::Sphere, 16));
  return v;
}

View testView(const LightSettings& light = {}, Colour background = {1, 1, 1, 1}) {
  Page page;
  page.width = 200;
  page.height = 160;
  page.background = background;
  return makeView("test", CameraSettings{}, page, unitVolume(), light);
}

struct FlySpec {
  double light;      // L of the fly under the light at the eye (front-facing)
  bool front = true;  // false: the normal points away from the eye (L would be -light)
  float random = 0.5f;
};

// Flies on the plane y = 0.5, on a grid across the middle of the page, one
// fly per spec, each at its own place.
Swarm swarmOf(const std::vector<FlySpec>& specs) {
  Swarm s;
  s.name = "test";
  const size_t side = size_t(std::ceil(std::sqrt(double(specs.size()))));
  for (size_t i = 0; i < specs.size(); ++i) {
    const double u = side > 1 ? double(i % side) / double(side - 1) : 0.5;
    const double w = side > 1 ? double(i / side) / double(side - 1) : 0.5;
    const double l = specs[i].light;
    const float nx = float(std::sqrt(std::max(0.0, 1.0 - l * l)));
    const float ny = float(specs[i].front ? -l : l);
    s.add(Vec3f(float(0.2 + 0.6 * u), 0.5f, float(0.2 + 0.6 * w)), Vec3f(nx, ny, 0.0f), specs[i].random);
  }
  return s;
}

std::unique_ptr<Visualiser> visualiser(const std::string& type, const std::string& tomlText = "") {
  toml::table t = toml::parse(tomlText, std::string("vis.toml"));
  Params p(&t, "vis.toml", "test visualiser");
  return makeVisualiser(type, p);
}

const Colour kInk{0.2, 0.4, 0.6, 1.0};

MarkList drawOf(const Visualiser& v, const Swarm& s, const View& view, const std::vector<uint8_t>* labels = nullptr,
                double spacing = 0.02, Colour colour = kInk) {
  SwarmStyle style{"test", colour, 0, true};
  Session session;
  SwarmInView in{session, s, style, view, unitVolume(), labels};
  in.spacing = spacing;
  MarkList out;
  v.draw(in, out);
  return out;
}

// The fly each dot was drawn for, by its projected centre.
std::vector<size_t> drawnFlies(const MarkList& ml, const Swarm& s, const Camera& cam) {
  std::vector<size_t> out;
  for (const Mark& m : ml.marks) {
    const auto& p = ml.point(m);
    size_t found = SIZE_MAX;
    for (size_t i = 0; i < s.size(); ++i) {
      const auto q = cam.project(Vec3d(s.position[i]));
      if (std::abs(q.x - p[0]) < 1e-3 && std::abs(q.y - p[1]) < 1e-3) found = i;
    }
    EXPECT_NE(found, SIZE_MAX) << "a dot at (" << p[0] << ", " << p[1] << ") matches no fly";
    out.push_back(found);
  }
  return out;
}

std::vector<size_t> indicesWhere(const std::vector<FlySpec>& specs, const std::function<bool(const FlySpec&)>& keep) {
  std::vector<size_t> out;
  for (size_t i = 0; i < specs.size(); ++i)
    if (keep(specs[i])) out.push_back(i);
  return out;
}

// Lights on a grid away from any threshold used below, front and back faces.
std::vector<FlySpec> mixedFlies() {
  std::vector<FlySpec> specs;
  for (int k = 0; k < 20; ++k) specs.push_back({(k + 0.5) / 20.0, true, float((k * 7 % 20 + 0.5) / 20.0)});
  for (int k = 0; k < 6; ++k) specs.push_back({(k + 0.5) / 6.0, false, 0.9f});
  return specs;
}

}  // namespace

using vf::test::SplitMix;

// ---------------------------------------------------------------------------
// The equations.

TEST(StippleShading, ScaledFactorIsEq56) {
  for (double c : {0.5, 1.0, 2.0, 3.5})
    for (double l : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0})
      EXPECT_NEAR(scaledStippleFactor(l, c), std::pow(kSqrt3Over2Pi * (1.0 - l), c), 1e-12) << "L " << l << " c " << c;
  EXPECT_NEAR(scaledStippleFactor(0.0, 1.0), 0.27566444771089604, 1e-12);  // √3/(2π)
  EXPECT_DOUBLE_EQ(scaledStippleFactor(1.0, 0.5), 0.0) << "a fully lit fly gets no dot";
  // L outside 0..1 is clamped.
  EXPECT_DOUBLE_EQ(scaledStippleFactor(-0.5, 0.5), scaledStippleFactor(0.0, 0.5));
  EXPECT_DOUBLE_EQ(scaledStippleFactor(1.5, 0.5), 0.0);
  // Darker flies get larger dots.
  EXPECT_GT(scaledStippleFactor(0.2, 0.5), scaledStippleFactor(0.6, 0.5));
}

TEST(StippleShading, HalfPowerLeavesTheFractionLOfPaperWhite) {
  // Eq 5.8: with c = ½ and S_max = σ′, a triangle of the hexagonal lattice
  // (area ¼√3σ′²) holds three sixths of a dot (½πS²), so the inked fraction
  // is 1 − L.
  for (double sigma : {1.0, 0.37}) {
    for (double l : {0.0, 0.1, 0.3, 0.5, 0.8, 0.95, 1.0}) {
      const double s = sigma * scaledStippleFactor(l, 0.5);
      const double inked = 0.5 * M_PI * s * s / (0.25 * std::sqrt(3.0) * sigma * sigma);
      EXPECT_NEAR(inked, 1.0 - l, 1e-12) << "L " << l << " sigma " << sigma;
    }
  }
}

TEST(StippleShading, DensityKeepsAFlyWhenItsValueExceedsLToTheC) {
  EXPECT_TRUE(densityStippleKeeps(0.51, 0.5, 1.0));
  EXPECT_FALSE(densityStippleKeeps(0.49, 0.5, 1.0));
  EXPECT_FALSE(densityStippleKeeps(0.5, 0.5, 1.0)) << "v must exceed L^c, not equal it";
  // c = 2: L = 0.5 gives 0.25.
  EXPECT_TRUE(densityStippleKeeps(0.26, 0.5, 2.0));
  EXPECT_FALSE(densityStippleKeeps(0.24, 0.5, 2.0));
  // c = ½: L = 0.25 gives 0.5.
  EXPECT_TRUE(densityStippleKeeps(0.51, 0.25, 0.5));
  EXPECT_FALSE(densityStippleKeeps(0.49, 0.25, 0.5));
  // Unlit: every fly but v = 0; fully lit: none.
  EXPECT_TRUE(densityStippleKeeps(0.001f, 0.0, 1.0));
  EXPECT_FALSE(densityStippleKeeps(0.0, 0.0, 1.0));
  EXPECT_FALSE(densityStippleKeeps(0.9999, 1.0, 1.0));
  // L is clamped to 0..1.
  EXPECT_FALSE(densityStippleKeeps(0.9999, 3.0, 1.0));
  EXPECT_TRUE(densityStippleKeeps(0.001, -2.0, 1.0));
}

TEST(StippleShading, InkAndDiffuseTones) {
  const Colour ink{0.2, 0.4, 0.6, 0.8}, paper{1.0, 0.9, 0.8, 1.0};
  Colour c = inkTone(ink, paper, 0.0);
  EXPECT_DOUBLE_EQ(c.r, 0.2);
  EXPECT_DOUBLE_EQ(c.g, 0.4);
  EXPECT_DOUBLE_EQ(c.b, 0.6);
  EXPECT_DOUBLE_EQ(c.a, 0.8) << "the ink's alpha is kept";
  c = inkTone(ink, paper, 1.0);
  EXPECT_DOUBLE_EQ(c.r, 1.0);
  EXPECT_DOUBLE_EQ(c.g, 0.9);
  EXPECT_DOUBLE_EQ(c.b, 0.8);
  EXPECT_DOUBLE_EQ(c.a, 0.8);
  c = inkTone(ink, paper, 0.25);
  EXPECT_NEAR(c.r, 0.2 + 0.8 * 0.25, 1e-12);
  EXPECT_NEAR(c.g, 0.4 + 0.5 * 0.25, 1e-12);
  EXPECT_NEAR(c.b, 0.6 + 0.2 * 0.25, 1e-12);
  c = inkTone(ink, paper, 7.0);  // clamped
  EXPECT_DOUBLE_EQ(c.r, 1.0);

  c = diffuseTone(ink, 0.5);
  EXPECT_NEAR(c.r, 0.1, 1e-12);
  EXPECT_NEAR(c.g, 0.2, 1e-12);
  EXPECT_NEAR(c.b, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(c.a, 0.8);
  c = diffuseTone(ink, -1.0);
  EXPECT_DOUBLE_EQ(c.r, 0.0);
  c = diffuseTone(ink, 2.0);
  EXPECT_DOUBLE_EQ(c.b, 0.6);
}

// ---------------------------------------------------------------------------
// Lighting.

TEST(Lighting, AtTheEyeOneSidedIsTheClampedCosine) {
  const View v = testView();
  ASSERT_EQ(v.light.sources.size(), 1u);
  EXPECT_TRUE(v.light.sources[0].atEye);
  EXPECT_FALSE(v.light.twoSided);
  const Camera& cam = v.camera;
  const Vec3d p(0.5, 0.5, 0.5), e = cam.toEye(p), r = cam.right();
  EXPECT_NEAR(e.y(), -1.0, 1e-12) << "the default camera looks from -y";
  for (double deg : {0.0, 30.0, 60.0, 89.0, 91.0, 120.0, 180.0}) {
    const double a = deg * M_PI / 180.0;
    const Vec3d n = e * std::cos(a) + r * std::sin(a);
    EXPECT_NEAR(v.light.diffuse(n, p, cam), std::max(std::cos(a), 0.0), 1e-12) << deg << " degrees";
  }
}

TEST(Lighting, TwoSidedIsTheAbsoluteCosine) {
  LightSettings s;
  s.twoSided = true;
  const View v = testView(s);
  EXPECT_TRUE(v.light.twoSided);
  const Camera& cam = v.camera;
  const Vec3d p(0.3, 0.4, 0.6), e = cam.toEye(p), u = cam.up();
  for (double deg : {0.0, 45.0, 100.0, 150.0, 180.0}) {
    const double a = deg * M_PI / 180.0;
    const Vec3d n = e * std::cos(a) + u * std::sin(a);
    EXPECT_NEAR(v.light.diffuse(n, p, cam), std::abs(std::cos(a)), 1e-12) << deg << " degrees";
  }
}

TEST(Lighting, AtTheEyeInPerspectiveFollowsThePoint) {
  CameraSettings cs;
  cs.perspective = true;
  const View v = makeView("p", cs, Page{}, unitVolume());
  const Camera& cam = v.camera;
  // A normal facing straight at the eye from p is lit fully; the same normal
  // at another point is not, since the eye direction differs.
  const Vec3d p(0.2, 0.5, 0.8), q(0.8, 0.5, 0.2);
  Vec3d n = cam.eye() - p;
  n.normalize();
  EXPECT_NEAR(v.light.diffuse(n, p, cam), 1.0, 1e-12);
  Vec3d toQ = cam.eye() - q;
  toQ.normalize();
  EXPECT_NEAR(v.light.diffuse(n, q, cam), n.dot(toQ), 1e-12);
  EXPECT_LT(v.light.diffuse(n, q, cam), 0.99);
}

TEST(Lighting, CameraSpaceDirectionsFollowTheCamera) {
  CameraSettings cs;
  cs.azimuthDeg = 30;
  cs.elevationDeg = 20;
  Camera cam(cs, unitVolume().windowExtent(), 300, 200, unitVolume().patientRotation());
  LightSettings s;
  s.directions = {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1)};
  s.weights = {1, 1, 1};
  const Lighting l = resolveLighting(s, cam, unitVolume());
  ASSERT_EQ(l.sources.size(), 3u);
  for (const auto& src : l.sources) EXPECT_FALSE(src.atEye);
  EXPECT_NEAR((l.sources[0].direction - cam.right()).length(), 0.0, 1e-12) << "x is the camera's right";
  EXPECT_NEAR((l.sources[1].direction - cam.up()).length(), 0.0, 1e-12) << "y is its up";
  EXPECT_NEAR((l.sources[2].direction + cam.forward()).length(), 0.0, 1e-12) << "z points to the viewer";

  // One light from the upper right in camera space.
  LightSettings one;
  one.directions = {Vec3d(1, 1, 0) / std::sqrt(2.0)};
  const Lighting l1 = resolveLighting(one, cam, unitVolume());
  ASSERT_EQ(l1.sources.size(), 1u);
  EXPECT_DOUBLE_EQ(l1.sources[0].weight, 1.0);
  const Vec3d p(0.5, 0.5, 0.5);
  EXPECT_NEAR(l1.diffuse(cam.right(), p, cam), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(l1.diffuse(cam.up(), p, cam), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(l1.diffuse(-cam.forward(), p, cam), 0.0, 1e-12) << "a normal facing the eye is unlit from the side";
  EXPECT_NEAR(l1.diffuse(-cam.right(), p, cam), 0.0, 1e-12);
  // The direction is fixed: it does not depend on the point.
  EXPECT_DOUBLE_EQ(l1.diffuse(cam.right(), Vec3d(0, 0, 0), cam), l1.diffuse(cam.right(), Vec3d(1, 1, 1), cam));
}

TEST(Lighting, WorldDirectionsAreInThePatientFrame) {
  // A volume whose index x axis points posterior (+y in LPS) and y axis to
  // the patient's right (-x): patient = D, window = Dᵀ·patient.
  VoxelData d;
  d.dims = {4, 4, 4};
  d.values.assign(64, 0.0f);
  d.values[0] = 1.0f;
  d.direction = openvdb::math::Mat3d::identity();
  d.direction[0][0] = 0;
  d.direction[1][1] = 0;
  d.direction[1][0] = 1;   // column 0 = (0, 1, 0)
  d.direction[0][1] = -1;  // column 1 = (-1, 0, 0)
  const Volume vol(std::move(d));
  Camera cam(CameraSettings{}, vol.windowExtent(), 100, 100, vol.patientRotation());
  LightSettings s;
  s.inCamera = false;
  s.directions = {Vec3d(0, 1, 0), Vec3d(1, 0, 0), Vec3d(0, 0, 1)};
  const Lighting l = resolveLighting(s, cam, vol);
  ASSERT_EQ(l.sources.size(), 3u);
  EXPECT_NEAR((l.sources[0].direction - Vec3d(1, 0, 0)).length(), 0.0, 1e-12) << "posterior is window +x";
  EXPECT_NEAR((l.sources[1].direction - Vec3d(0, -1, 0)).length(), 0.0, 1e-12) << "patient left is window -y";
  EXPECT_NEAR((l.sources[2].direction - Vec3d(0, 0, 1)).length(), 0.0, 1e-12);
  for (const auto& src : l.sources) EXPECT_NEAR(src.weight, 1.0 / 3.0, 1e-12) << "equal weights summing to 1";
  // On the phantom (identity frame) a world direction is the window direction
  // whatever the camera.
  CameraSettings turned;
  turned.azimuthDeg = 75;
  Camera cam2(turned, unitVolume().windowExtent(), 100, 100, unitVolume().patientRotation());
  LightSettings w;
  w.inCamera = false;
  w.directions = {Vec3d(0, 0, 1)};
  const Lighting lw = resolveLighting(w, cam2, unitVolume());
  EXPECT_NEAR((lw.sources[0].direction - Vec3d(0, 0, 1)).length(), 0.0, 1e-12);
}

TEST(Lighting, TwoWeightedLightsAddUp) {
  const View base = testView();
  const Camera& cam = base.camera;
  LightSettings s;
  s.directions = {Vec3d(1, 0, 0), Vec3d(0, 1, 0)};  // camera right and up
  s.weights = {0.3, 0.5};
  const Lighting l = resolveLighting(s, cam, unitVolume());
  const Vec3d p(0.5, 0.5, 0.5);
  const double h = std::sqrt(0.5);
  EXPECT_NEAR(l.diffuse(cam.right(), p, cam), 0.3, 1e-12);
  EXPECT_NEAR(l.diffuse(cam.up(), p, cam), 0.5, 1e-12);
  EXPECT_NEAR(l.diffuse((cam.right() + cam.up()) * h, p, cam), 0.8 * h, 1e-12);
  // Facing one light and away from the other: one-sided drops the negative term...
  EXPECT_NEAR(l.diffuse((cam.right() - cam.up()) * h, p, cam), 0.3 * h, 1e-12);
  // ...two-sided adds its magnitude.
  s.twoSided = true;
  const Lighting l2 = resolveLighting(s, cam, unitVolume());
  EXPECT_NEAR(l2.diffuse((cam.right() - cam.up()) * h, p, cam), 0.8 * h, 1e-12);
  // Without weights the two share equally.
  LightSettings eq;
  eq.directions = s.directions;
  const Lighting le = resolveLighting(eq, cam, unitVolume());
  EXPECT_NEAR(le.diffuse(cam.right(), p, cam), 0.5, 1e-12);
  EXPECT_NEAR(le.diffuse((cam.right() + cam.up()) * h, p, cam), h, 1e-12);
}

TEST(Lighting, SumIsClampedToOne) {
  const View base = testView();
  const Camera& cam = base.camera;
  LightSettings s;
  s.directions = {Vec3d(0, 0, 1), Vec3d(0, 0, 1)};
  s.weights = {1.0, 1.0};
  const Lighting l = resolveLighting(s, cam, unitVolume());
  const Vec3d p(0.5, 0.5, 0.5);
  EXPECT_DOUBLE_EQ(l.diffuse(cam.toEye(p), p, cam), 1.0);
  const double a = 70 * M_PI / 180.0;  // 2 cos 70° = 0.684: not clamped
  const Vec3d n = cam.toEye(p) * std::cos(a) + cam.right() * std::sin(a);
  EXPECT_NEAR(l.diffuse(n, p, cam), 2 * std::cos(a), 1e-12);
}

// ---------------------------------------------------------------------------
// The visualisers on the fixed swarm.

TEST(Visualisers, TheFixedSwarmIsLitAsDesigned) {
  const View v = testView();
  const auto specs = mixedFlies();
  const Swarm s = swarmOf(specs);
  for (size_t i = 0; i < s.size(); ++i) {
    const double l = v.light.diffuse(Vec3d(s.normal[i]), Vec3d(s.position[i]), v.camera);
    EXPECT_NEAR(l, specs[i].front ? specs[i].light : 0.0, 1e-6) << i;
    const auto q = v.camera.project(Vec3d(s.position[i]));
    EXPECT_TRUE(q.inFront && q.x > 0 && q.x < 200 && q.y > 0 && q.y < 160) << i;
  }
}

TEST(Visualisers, StippleDrawsEveryFrontFacingFlyInItsInkTone) {
  const View v = testView();
  const auto specs = mixedFlies();
  const Swarm s = swarmOf(specs);
  auto vis = visualiser("Stipple", "size = \"0.5 pt\"");
  const MarkList ml = drawOf(*vis, s, v);
  EXPECT_EQ(drawnFlies(ml, s, v.camera), indicesWhere(specs, [](const FlySpec& f) { return f.front; }));
  ASSERT_EQ(ml.count(Mark::Kind::Dot), ml.size());
  const auto drawn = drawnFlies(ml, s, v.camera);
  for (size_t k = 0; k < ml.size(); ++k) {
    const Mark& m = ml.marks[k];
    const size_t i = drawn[k];
    EXPECT_FLOAT_EQ(m.size, 0.5f);
    const Colour want = inkTone(kInk, Colour{1, 1, 1, 1}, specs[i].light);
    EXPECT_NEAR(m.colour.r, want.r, 1e-6);
    EXPECT_NEAR(m.colour.g, want.g, 1e-6);
    EXPECT_NEAR(m.colour.b, want.b, 1e-6);
    EXPECT_FLOAT_EQ(m.depth, float(v.camera.project(Vec3d(s.position[i])).depth));
  }
}

TEST(Visualisers, StippleFadesTowardsThePageColourAndDiffuseDarkens) {
  const Colour page{1.0, 0.9, 0.7, 1.0};
  const View v = testView({}, page);
  const std::vector<FlySpec> specs{{0.25}, {0.75}};
  const Swarm s = swarmOf(specs);
  const MarkList ink = drawOf(*visualiser("Stipple", "size = 1"), s, v);
  ASSERT_EQ(ink.size(), 2u);
  EXPECT_NEAR(ink.marks[1].colour.r, inkTone(kInk, page, 0.75).r, 1e-6);
  EXPECT_NEAR(ink.marks[1].colour.g, inkTone(kInk, page, 0.75).g, 1e-6);
  EXPECT_NEAR(ink.marks[1].colour.b, 0.6 + 0.1 * 0.75, 1e-6);
  // A transparent page fades towards white.
  const View clear = testView({}, Colour{0.3, 0.3, 0.3, 0.0});
  const MarkList onClear = drawOf(*visualiser("Stipple", "size = 1"), s, clear);
  ASSERT_EQ(onClear.size(), 2u);
  EXPECT_NEAR(onClear.marks[0].colour.r, 0.2 + 0.8 * 0.25, 1e-6);
  const MarkList dif = drawOf(*visualiser("Stipple", "size = 1\nshade = \"diffuse\""), s, v);
  ASSERT_EQ(dif.size(), 2u);
  EXPECT_NEAR(dif.marks[0].colour.r, 0.2 * 0.25, 1e-6);
  EXPECT_NEAR(dif.marks[1].colour.b, 0.6 * 0.75, 1e-6);
}

TEST(Visualisers, StippleSizeInSpacingsUsesThePageSpacing) {
  const View v = testView();
  const Swarm s = swarmOf({{0.1}, {0.2}, {0.3}});
  const double spacing = 0.013;
  const MarkList def = drawOf(*visualiser("Stipple"), s, v, nullptr, spacing);
  ASSERT_EQ(def.size(), 3u);
  EXPECT_NEAR(def.marks[0].size, 0.35 * spacing * v.camera.scale(), 1e-5) << "default 0.35 spacing";
  const MarkList two = drawOf(*visualiser("Stipple", "size = \"2 spacing\""), s, v, nullptr, spacing);
  ASSERT_EQ(two.size(), 3u);
  EXPECT_NEAR(two.marks[2].size, 2 * spacing * v.camera.scale(), 1e-5);
  const MarkList mm = drawOf(*visualiser("Stipple", "size = \"0.2 mm\""), s, v, nullptr, spacing);
  ASSERT_EQ(mm.size(), 3u);
  EXPECT_NEAR(mm.marks[1].size, 0.2 * 72 / 25.4, 1e-5) << "a physical size ignores the spacing";
}

TEST(Visualisers, StippleScaledThresholdAndSizes) {
  const View v = testView();
  const auto specs = mixedFlies();
  const Swarm s = swarmOf(specs);
  for (double t : {1.0, 0.61, 0.3, 0.0}) {
    for (double c : {0.5, 1.0, 2.0}) {
      auto vis = visualiser("StippleScaled", "max_size = \"3 pt\"\nthreshold = " + std::to_string(t) +
                                                 "\npower = " + std::to_string(c));
      const MarkList ml = drawOf(*vis, s, v);
      const auto drawn = drawnFlies(ml, s, v.camera);
      // Flies over the threshold get no dot, nor do those whose dot would be
      // too small to print (3 pt · f(0.975)² is 1.4e-4 pt for c = 2).
      EXPECT_EQ(drawn, indicesWhere(specs, [&](const FlySpec& f) {
                  return f.front && f.light <= t && 3.0 * std::pow(kSqrt3Over2Pi * (1 - f.light), c) >= kMinDotRadius;
                }))
          << "threshold " << t << " power " << c;
      for (size_t k = 0; k < ml.size(); ++k)
        EXPECT_NEAR(ml.marks[k].size, 3.0 * std::pow(kSqrt3Over2Pi * (1 - specs[drawn[k]].light), c), 1e-5)
            << "fly " << drawn[k];
      for (const Mark& m : ml.marks) {
        EXPECT_EQ(m.colour.r, kInk.r) << "StippleScaled keeps the ink colour";
        EXPECT_EQ(m.colour.a, kInk.a);
      }
    }
  }
}

TEST(Visualisers, StippleScaledDefaultsToOneSpacingAndHalfPower) {
  const View v = testView();
  const std::vector<FlySpec> specs{{0.0}, {0.2}, {0.6}, {1.0}};
  const Swarm s = swarmOf(specs);
  const double spacing = 0.02;
  const MarkList ml = drawOf(*visualiser("StippleScaled"), s, v, nullptr, spacing);
  // L = 0 faces sideways (n·e = 0) and is culled; L = 1 gets a zero dot, which is not written.
  ASSERT_EQ(drawnFlies(ml, s, v.camera), (std::vector<size_t>{1, 2}));
  const double smax = spacing * v.camera.scale();
  EXPECT_NEAR(ml.marks[0].size, smax * std::sqrt(kSqrt3Over2Pi * 0.8), 1e-5);
  EXPECT_NEAR(ml.marks[1].size, smax * std::sqrt(kSqrt3Over2Pi * 0.4), 1e-5);
}

TEST(Visualisers, StippleDensityKeepsExactlyTheFliesWithVAboveLToTheC) {
  const View v = testView();
  SplitMix rng{42};
  for (double c : {1.0, 0.5, 3.0}) {
    std::vector<FlySpec> specs;
    while (specs.size() < 300) {
      const double l = 0.05 + 0.9 * rng.next();
      const float r = float(rng.next());
      if (std::abs(r - std::pow(l, c)) < 1e-3) continue;  // stay clear of the boundary
      specs.push_back({l, rng.next() < 0.8, r});
    }
    const Swarm s = swarmOf(specs);
    auto vis = visualiser("StippleDensity", "size = 0.4\npower = " + std::to_string(c));
    const MarkList ml = drawOf(*vis, s, v);
    EXPECT_EQ(drawnFlies(ml, s, v.camera),
              indicesWhere(specs, [&](const FlySpec& f) { return f.front && f.random > std::pow(f.light, c); }))
        << "power " << c;
    for (const Mark& m : ml.marks) {
      EXPECT_FLOAT_EQ(m.size, 0.4f);
      EXPECT_EQ(m.colour.g, kInk.g);
    }
    // The threshold removes the flies lit above it as well.
    auto cut = visualiser("StippleDensity", "size = 0.4\nthreshold = 0.5\npower = " + std::to_string(c));
    EXPECT_EQ(drawnFlies(drawOf(*cut, s, v), s, v.camera),
              indicesWhere(specs, [&](const FlySpec& f) {
                return f.front && f.light <= 0.5 && f.random > std::pow(f.light, c);
              }));
  }
}

TEST(Visualisers, StippleDensityDrawsTheFractionOneMinusLToTheC) {
  const View v = testView();
  SplitMix rng{7};
  const size_t n = 4000;
  for (double l : {0.2, 0.5, 0.8}) {
    std::vector<FlySpec> specs;
    for (size_t i = 0; i < n; ++i) specs.push_back({l, true, float(rng.next())});
    const Swarm s = swarmOf(specs);
    for (double c : {1.0, 2.0}) {
      auto vis = visualiser("StippleDensity", "size = 0.2\npower = " + std::to_string(c));
      const double frac = double(drawOf(*vis, s, v).size()) / double(n);
      const double want = 1.0 - std::pow(l, c);
      // 4 standard deviations of a binomial fraction of 4000.
      EXPECT_NEAR(frac, want, 4 * std::sqrt(want * (1 - want) / double(n)) + 1e-3) << "L " << l << " c " << c;
    }
  }
}

TEST(Visualisers, HideDrawsNothing) {
  const View v = testView();
  const Swarm s = swarmOf(mixedFlies());
  auto vis = visualiser("Hide");
  EXPECT_TRUE(drawOf(*vis, s, v).empty());
  std::vector<uint8_t> labels(s.size(), 1);
  EXPECT_TRUE(drawOf(*vis, s, v, &labels).empty()) << "not even a filtering swarm's visible flies";
  test::expectBadInput([] { visualiser("Hide", "size = 1"); }, {"vis.toml:1", "unknown key 'size'"});
}

TEST(Visualisers, CullBackFacesOffDrawsTheBackFacingFliesToo) {
  const View v = testView();
  const auto specs = mixedFlies();
  const Swarm s = swarmOf(specs);
  const auto front = indicesWhere(specs, [](const FlySpec& f) { return f.front; });
  std::vector<size_t> all(specs.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  for (const std::string type : {"Dots", "Stipple", "StippleScaled", "StippleDensity"}) {
    const std::string size = type == "Dots" ? "radius = 1\n" : type == "StippleScaled" ? "max_size = 2\n" : "size = 1\n";
    const auto culled = drawnFlies(drawOf(*visualiser(type, size + "cull_back_faces = true"), s, v), s, v.camera);
    const auto kept = drawnFlies(drawOf(*visualiser(type, size + "cull_back_faces = false"), s, v), s, v.camera);
    const auto byDefault = drawnFlies(drawOf(*visualiser(type, size), s, v), s, v.camera);
    EXPECT_EQ(byDefault, culled) << type << ": culling is the default";
    for (size_t i : culled) EXPECT_TRUE(specs[i].front) << type << ": back-facing fly " << i << " drawn";
    if (type == "Dots" || type == "Stipple") {
      EXPECT_EQ(culled, front) << type;
      EXPECT_EQ(kept, all) << type;
    }
    // A back-facing fly is unlit (L = 0) under the light at the eye, so every
    // visualiser draws it (StippleDensity too: its v = 0.9 > 0) when not
    // culled, and nothing else changes.
    std::vector<size_t> want = culled;
    for (size_t i = 0; i < specs.size(); ++i)
      if (!specs[i].front) want.push_back(i);
    std::sort(want.begin(), want.end());
    EXPECT_EQ(kept, want) << type;
  }
}

TEST(Visualisers, FilteredSwarmsDrawOnlyTheFliesTheViewSees) {
  const View v = testView();
  auto specs = mixedFlies();
  for (auto& f : specs) f.random = 0.999f;  // StippleDensity keeps every lit fly below L = 0.999
  const Swarm s = swarmOf(specs);
  // Labels as the visibility stage would give them: back faces 0, and of the
  // front faces a mix of seen (1), behind one surface (2), and deeper (255).
  std::vector<uint8_t> labels(s.size(), kNotDrawn);
  std::vector<size_t> seen;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!specs[i].front) continue;
    labels[i] = i % 3 == 0 ? uint8_t(1) : i % 3 == 1 ? uint8_t(2) : kOccludedDeeper;
    if (labels[i] == 1) seen.push_back(i);
  }
  ASSERT_GE(seen.size(), 5u);
  for (const std::string type : {"Dots", "Stipple", "StippleScaled", "StippleDensity"}) {
    const std::string size = type == "Dots" ? "radius = 1" : type == "StippleScaled" ? "max_size = 2" : "size = 1";
    // cull_back_faces only applies to unfiltered swarms.
    for (const std::string cull : {"true", "false"}) {
      const MarkList ml = drawOf(*visualiser(type, size + "\ncull_back_faces = " + cull), s, v, &labels);
      EXPECT_EQ(drawnFlies(ml, s, v.camera), seen) << type << " cull " << cull;
    }
  }
  // Dots with behind_opacity also draws the second surface faintly, never the deeper ones.
  const MarkList ml = drawOf(*visualiser("Dots", "behind_opacity = 0.3"), s, v, &labels);
  const auto drawn = drawnFlies(ml, s, v.camera);
  std::vector<size_t> want;
  for (size_t i = 0; i < s.size(); ++i)
    if (labels[i] == 1 || labels[i] == 2) want.push_back(i);
  EXPECT_EQ(drawn, want);
  for (size_t k = 0; k < drawn.size(); ++k)
    EXPECT_DOUBLE_EQ(ml.marks[k].colour.a, labels[drawn[k]] == 1 ? 1.0 : 0.3) << "fly " << drawn[k];
}

TEST(Visualisers, FliesOffThePageOrBehindTheEyeAreSkipped) {
  const View v = testView();
  Swarm s = swarmOf({{0.3}, {0.3}});  // lit 0.3, random 0.5: every visualiser draws them
  const Vec3f n = s.normal[0];
  s.add(Vec3f(9.0f, 0.5f, 0.5f), n, 0.5f);    // far to the right of the page
  s.add(Vec3f(0.5f, 0.5f, -7.0f), n, 0.5f);   // far below it
  s.add(Vec3f(0.5f, -50.0f, 0.5f), n, 0.5f);  // behind the orthographic eye
  for (const std::string type : {"Dots", "Stipple", "StippleDensity"})
    EXPECT_EQ(drawnFlies(drawOf(*visualiser(type), s, v), s, v.camera), (std::vector<size_t>{0, 1})) << type;
  EXPECT_EQ(drawnFlies(drawOf(*visualiser("StippleScaled"), s, v), s, v.camera), (std::vector<size_t>{0, 1}));
}

TEST(Visualisers, MarksKeepTheirFlyDepth) {
  const View v = testView();
  Swarm s;
  s.add(Vec3f(0.4f, 0.2f, 0.5f), Vec3f(0, -1, 0), 0.5f);
  s.add(Vec3f(0.6f, 0.8f, 0.5f), Vec3f(0, -1, 0), 0.5f);
  const MarkList ml = drawOf(*visualiser("Dots"), s, v);
  ASSERT_EQ(ml.size(), 2u);
  EXPECT_NEAR(ml.marks[1].depth - ml.marks[0].depth, 0.6, 1e-5) << "depth is along the view direction, +y here";
}

TEST(Visualisers, BadParametersNameTheKey) {
  test::expectBadInput([] { visualiser("Stipple", "shade = \"flat\""); }, {"vis.toml:1", "'shade' must be \"ink\" or \"diffuse\""});
  test::expectBadInput([] { visualiser("StippleScaled", "\npower = 0"); }, {"vis.toml:2", "'power'"});
  test::expectBadInput([] { visualiser("StippleScaled", "threshold = 1.5"); }, {"vis.toml:1", "'threshold' must be in 0..1"});
  test::expectBadInput([] { visualiser("StippleDensity", "threshold = -0.1"); }, {"vis.toml:1", "'threshold'"});
  test::expectBadInput([] { visualiser("StippleDensity", "power = 65"); }, {"vis.toml:1", "'power'"});
  test::expectBadInput([] { visualiser("Stipple", "sise = 1"); }, {"vis.toml:1", "unknown key 'sise'", "size"});
  test::expectBadInput([] { visualiser("StippleScaled", "size = 1"); }, {"vis.toml:1", "unknown key 'size'", "max_size"});
  test::expectBadInput([] { visualiser("Stipple", "cull_back_faces = 1"); }, {"vis.toml:1", "'cull_back_faces' must be true or false"});
  test::expectBadInput([] { visualiser("Stippel"); }, {"unknown visualiser 'Stippel'", "StippleScaled"});
}

// ---------------------------------------------------------------------------
// MarkSize.

TEST(MarkSize, ParsesTheThreeUnitsAndBareNumbers) {
  MarkSize m;
  ASSERT_TRUE(MarkSize::parse("0.2 mm", m));
  EXPECT_DOUBLE_EQ(m.value, 0.2 * 72.0 / 25.4);
  EXPECT_FALSE(m.inSpacings);
  ASSERT_TRUE(MarkSize::parse("0.6 pt", m));
  EXPECT_DOUBLE_EQ(m.value, 0.6);
  EXPECT_FALSE(m.inSpacings);
  ASSERT_TRUE(MarkSize::parse("0.4 spacing", m));
  EXPECT_DOUBLE_EQ(m.value, 0.4);
  EXPECT_TRUE(m.inSpacings);
  ASSERT_TRUE(MarkSize::parse("2 spacings", m));
  EXPECT_DOUBLE_EQ(m.value, 2.0);
  EXPECT_TRUE(m.inSpacings);
  ASSERT_TRUE(MarkSize::parse("1.5", m));
  EXPECT_DOUBLE_EQ(m.value, 1.5) << "a bare number is points";
  EXPECT_FALSE(m.inSpacings);
  ASSERT_TRUE(MarkSize::parse("0.5mm", m));
  EXPECT_DOUBLE_EQ(m.value, 0.5 * 72.0 / 25.4);
  ASSERT_TRUE(MarkSize::parse("3 pt  ", m));
  EXPECT_DOUBLE_EQ(m.value, 3.0);
  for (const char* bad : {"0.3 furlong", "mm", "", "big", "0.2 mm wide", "0.2 MM", "1 inch"})
    EXPECT_FALSE(MarkSize::parse(bad, m)) << "\"" << bad << "\"";
}

TEST(MarkSize, TextAndPoints) {
  MarkSize m;
  ASSERT_TRUE(MarkSize::parse("0.4 spacing", m));
  EXPECT_EQ(m.text(), "0.4 spacing");
  ASSERT_TRUE(MarkSize::parse("0.6", m));
  EXPECT_EQ(m.text(), "0.6 pt");
  const View v = testView();
  const Swarm s = swarmOf({{0.5}});
  const SwarmStyle style;
  Session session;
  SwarmInView in{session, s, style, v, unitVolume()};
  in.spacing = 0.05;
  EXPECT_NEAR(in.pageSpacing(), 0.05 * v.camera.scale(), 1e-12);
  EXPECT_DOUBLE_EQ((MarkSize{0.6, false}).points(in), 0.6);
  EXPECT_NEAR((MarkSize{0.4, true}).points(in), 0.4 * 0.05 * v.camera.scale(), 1e-12);
}

TEST(MarkSize, ReadRefusesBadUnitsAndValuesThatAreNotPositive) {
  auto read = [](const std::string& text) {
    toml::table t = toml::parse(text, std::string("m.toml"));
    Params p(&t, "m.toml", "[test]");
    return MarkSize::read(p, "size", "0.35 spacing", "");
  };
  EXPECT_DOUBLE_EQ(read("size = 0.7").value, 0.7);
  EXPECT_DOUBLE_EQ(read("size = 2").value, 2.0) << "an integer is points";
  EXPECT_TRUE(read("").inSpacings) << "the default applies";
  EXPECT_DOUBLE_EQ(read("").value, 0.35);
  EXPECT_DOUBLE_EQ(read("size = \"1 mm\"").value, 72.0 / 25.4);
  test::expectBadInput([&] { read("\nsize = \"0.3 furlong\""); }, {"m.toml:2", "[test]", "'size' must be a size", "0.3 furlong"});
  test::expectBadInput([&] { read("size = -1"); }, {"m.toml:1", "'size' must be positive"});
  test::expectBadInput([&] { read("size = 0"); }, {"m.toml:1", "'size' must be positive"});
  test::expectBadInput([&] { read("size = \"-0.2 mm\""); }, {"m.toml:1", "'size' must be positive"});
  test::expectBadInput([&] { read("size = \"0 spacing\""); }, {"m.toml:1", "'size' must be positive"});
  test::expectBadInput([&] { read("size = 5000"); }, {"m.toml:1", "'size'"});
  test::expectBadInput([&] { read("size = \"nan\""); }, {"m.toml:1", "'size'"});
  test::expectBadInput([&] { read("size = true"); }, {"m.toml:1", "'size' must be a number or a string with a unit"});
}

// The dot styles draw over chunks of the flies on all cores
// (drawShownFlies): the marks must be those of one pass in fly order. A
// swarm of many chunks is drawn whole and as a prefix that ends inside a
// chunk; the prefix's marks must be the whole's first ones, point for point.
TEST(Visualisers, DotStylesDrawInFlyOrderOverChunks) {
  const View v = testView();
  Swarm whole, prefix;
  const size_t n = 100000, k = 37123;
  uint32_t x = 12345;
  auto next = [&] { return (x = x * 1664525u + 1013904223u) / 4294967296.0; };
  for (size_t i = 0; i < n; ++i) {
    const double l = next();
    const bool front = next() < 0.8;
    const Vec3f p(float(0.1 + 0.8 * next()), 0.5f, float(0.1 + 0.8 * next()));
    const Vec3f nrm(float(std::sqrt(1.0 - l * l)), float(front ? -l : l), 0.0f);
    const float r = float(next());
    whole.add(p, nrm, r);
    if (i < k) prefix.add(p, nrm, r);
  }
  for (const std::string type : {"Dots", "Stipple", "StippleScaled"}) {
    const std::string size = type == "Dots" ? "radius = 1\n" : type == "StippleScaled" ? "max_size = 2\n" : "size = 1\n";
    const auto vis = visualiser(type, size);
    const MarkList all = drawOf(*vis, whole, v), first = drawOf(*vis, prefix, v);
    ASSERT_GT(first.size(), 1000u) << type;
    ASSERT_GT(all.size(), first.size() + 1000) << type;
    for (size_t m = 1; m < all.size(); ++m) ASSERT_LT(all.marks[m - 1].fly, all.marks[m].fly) << type;
    for (size_t m = 0; m < first.size(); ++m) {
      const Mark &a = all.marks[m], &b = first.marks[m];
      ASSERT_EQ(a.fly, b.fly) << type << " mark " << m;
      EXPECT_EQ(a.size, b.size);
      EXPECT_EQ(a.depth, b.depth);
      EXPECT_EQ(all.point(a), first.point(b));
    }
    EXPECT_GE(all.marks[first.size()].fly, uint32_t(k)) << type;
  }
}
