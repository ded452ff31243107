// Suggestive contours (DeCarlo et al. 2003; styles/suggestive_contours.h):
// the zeros of the radial curvature κr where it grows along the projected
// view direction, traced on the blurred volume, drawn by SilhouetteFollow
// with suggestive = true. A sphere has none (κr = 1/R everywhere); a torus
// seen from a little above has them on the saddle-shaped inner top of its
// near half, where they continue the hole's near lip; the phantom head has
// them round its eye sockets, nose, mouth and ears.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "scene/runner.h"
#include "styles/suggestive_contours.h"
#include "styles/visualiser.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

struct Drawn {
  SuggestiveContourStats stats;
  MarkList marks;
  Camera camera;
  double silhouettePt = 0.0;  // the outlines SilhouetteFollow draws in the same view
};

double strokeLength(const MarkList& l) {
  double s = 0.0;
  for (const Mark& m : l.marks)
    for (uint32_t k = 1; k < m.count; ++k) {
      const auto &a = l.point(m, k - 1), &b = l.point(m, k);
      s += std::hypot(double(b[0] - a[0]), double(b[1] - a[1]));
    }
  return s;
}

// The suggestive contours alone, as ContourBase::draw makes them, of the
// first swarm of a scene; and the whole drawing's stroke length without them.
Drawn suggestive(const std::string& text, const SuggestiveContourSettings& set = {}) {
  test::RanScene r = test::runSceneText(text, 2, Backend::Reference, "suggestive.toml");
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  const SwarmSpec& spec = r.scene.swarms[0];
  SwarmInView in{*r.session, spec.swarm, spec.style, view, r.volume(), &seen.labels[0], seen.cones[0]};
  in.domain = spec.domain.get();
  if (!seen.depths.empty()) in.depths = seen.depths[0].get();
  in.spacing = seen.spacings[0];
  Drawn d{{}, {}, view.camera};
  d.stats = drawSuggestiveContours(in, set, d.marks);
  d.silhouettePt = strokeLength(visualise(*r.session, r.scene, r.volumes, view, seen).marks);
  return d;
}

std::string phantomScene(const std::string& shape, int size, const std::string& step, double elevation,
                         double azimuth = 0.0) {
  return "seed = 2\n[volume]\nphantom = \"" + shape + "\"\nsize = " + std::to_string(size) + "\n[camera]\nazimuth = " +
         std::to_string(azimuth) + "\nelevation = " + std::to_string(elevation) +
         "\n[output]\nfiles = [\"s.svg\"]\nwidth_mm = 80\nheight_mm = 80\ndpi = 100\n"
         "[[swarm]]\nname = \"solid\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " +
         (shape == "head" ? std::string("40") : std::string("128")) + "\nstep = " + step +
         "\n[swarm.visualiser]\ntype = \"SilhouetteFollow\"\n";
}

// The torus phantom: centre (0.5, 0.5, 0.5), axis z, radii R about the axis
// and r of the tube, window units.
constexpr double kR = 0.28, kTube = 0.12;

struct TorusPoint {
  Vec3d p;
  double dw;  // DŵKr, 1/window²
};

// The torus's visible suggestive contour points for an orthographic camera,
// from its analytic curvature: on the torus at (φ, θ), the normal curvature
// along the ring is cos θ / (R + r cos θ) and across it 1/r, the principal
// directions are ∂/∂φ and ∂/∂θ, so κr = (κφ a² + κθ b²) / (a² + b²) with a, b
// the components of e on them; DŵKr by differences along ŵ on (φ, θ).
std::vector<TorusPoint> analyticTorusContours(const Camera& cam, double minAngleDeg) {
  const Vec3d c(0.5, 0.5, 0.5), e = cam.toEye(c);
  auto at = [&](double phi, double th, Vec3d* n, Vec3d* w) {
    const Vec3d tp(-std::sin(phi), std::cos(phi), 0.0),
        tt(-std::cos(phi) * std::sin(th), -std::sin(phi) * std::sin(th), std::cos(th));
    const double a = tp.dot(e), b = tt.dot(e);
    if (n) *n = Vec3d(std::cos(th) * std::cos(phi), std::cos(th) * std::sin(phi), std::sin(th));
    if (w) *w = tp * a + tt * b;
    const double kp = std::cos(th) / (kR + kTube * std::cos(th)), kt = 1.0 / kTube;
    return (kp * a * a + kt * b * b) / (a * a + b * b);
  };
  auto surface = [&](double phi, double th) {
    return c + Vec3d((kR + kTube * std::cos(th)) * std::cos(phi), (kR + kTube * std::cos(th)) * std::sin(phi),
                     kTube * std::sin(th));
  };
  auto sdf = [&](const Vec3d& q) {
    const Vec3d d = q - c;
    return std::hypot(std::hypot(d[0], d[1]) - kR, d[2]) - kTube;
  };
  const int N = 720;
  const double h = 2 * M_PI / N, cosMin = std::cos(minAngleDeg * M_PI / 180.0);
  std::vector<TorusPoint> out;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const double phi = i * h, th = j * h;
      Vec3d n, w;
      const double k0 = at(phi, th, &n, &w), k1 = at(phi, th + h, nullptr, nullptr), k2 = at(phi + h, th, nullptr, nullptr);
      if ((k0 > 0) == (k1 > 0) && (k0 > 0) == (k2 > 0)) continue;
      const double ne = n.dot(e);
      if (!(ne > 0 && ne < cosMin)) continue;
      // DŵKr: a small step along ŵ in (φ, θ).
      const double wl = w.length();
      const Vec3d tp(-std::sin(phi), std::cos(phi), 0.0),
          tt(-std::cos(phi) * std::sin(th), -std::sin(phi) * std::sin(th), std::cos(th));
      const double dphi = w.dot(tp) / wl / (kR + kTube * std::cos(th)), dth = w.dot(tt) / wl / kTube, s = 1e-5;
      const double dw = (at(phi + s * dphi, th + s * dth, nullptr, nullptr) - at(phi - s * dphi, th - s * dth, nullptr, nullptr)) / (2 * s);
      if (!(dw > 0)) continue;
      // Seen: nothing of the torus between it and the eye.
      const Vec3d p = surface(phi, th);
      bool hidden = false;
      for (double t = 1e-3; t < 1.5 && !hidden;) {
        const double d = sdf(p + n * 1e-3 + e * t);
        hidden = d < 0;
        t += std::max(std::abs(d), 5e-4);
      }
      if (!hidden) out.push_back({p, dw});
    }
  return out;
}

}  // namespace

TEST(Suggestive, RadialCurvatureOfASphereIsOneOverItsRadius) {
  // f = 1 − |p − c|² / ρ² near the sphere |p − c| = ρ, bright inside: κr = 1/ρ
  // whatever the view, and convex positive as curvature.h has it.
  CameraSettings cs;
  cs.azimuthDeg = 30;
  cs.elevationDeg = 20;
  const Camera cam(cs, Vec3d(1.0), 200, 200);
  const Vec3d c(0.5, 0.5, 0.5);
  const double rho = 0.3;
  for (const Vec3d dir : {Vec3d(1, 0, 0), Vec3d(0, -1, 0), Vec3d(0.6, -0.64, 0.48)}) {
    const Vec3d p = c + dir * rho;
    FieldDerivatives d;
    d.value = 0.0;
    d.gradient = (p - c) * (-2.0 / (rho * rho));
    d.hessian = Mat3d::identity() * (-2.0 / (rho * rho));
    const RadialCurvature r = radialCurvature(cam, p, d);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.kr, 1.0 / rho, 1e-9);
    EXPECT_NEAR(r.w.dot(r.n), 0.0, 1e-12) << "w lies in the tangent plane";
  }
}

TEST(Suggestive, ASphereHasNone) {
  const Drawn d = suggestive(phantomScene("sphere", 64, "0.01", 20.0, 30.0));
  std::printf("sphere: %zu seeds, %zu curves, %zu strokes, silhouettes %.0f pt\n", d.stats.seeds, d.stats.curves,
              d.stats.strokes, d.silhouettePt);
  EXPECT_EQ(d.stats.strokes, 0u);
  EXPECT_EQ(d.marks.marks.size(), 0u);
  EXPECT_GT(d.silhouettePt, 100.0) << "the outline is drawn";
}

TEST(Suggestive, ATorusSeenEdgeOnHasNone) {
  // From elevation 0 the view sees only the outer half of the ring (the
  // hole is behind the near tube), where both curvatures are positive, so
  // κr > 0 everywhere it looks.
  const Drawn d = suggestive(phantomScene("torus", 80, "0.008", 0.0));
  std::printf("torus edge-on: %zu seeds, %zu strokes\n", d.stats.seeds, d.stats.strokes);
  EXPECT_EQ(d.stats.strokes, 0u);
}

TEST(Suggestive, ATorusSeenFromItsSideHasThemOnTheInnerTopOfTheNearHalf) {
  // From 25 degrees above the ring's plane the hole's near lip is an
  // occluding contour; past its ends the saddle-shaped inner top of the near
  // half carries the suggestive contours that continue it towards the sides
  // (DeCarlo et al. 2003, figure 4's torus). Drawn points against the
  // analytic ones, within 1.5 mm.
  const SuggestiveContourSettings set;
  const Drawn d = suggestive(phantomScene("torus", 80, "0.008", 25.0), set);
  const Camera& cam = d.camera;
  std::vector<TorusPoint> truth = analyticTorusContours(cam, set.minAngleDeg);
  ASSERT_GT(truth.size(), 50u);
  const double tol = 1.5 * 72.0 / 25.4;
  std::vector<std::array<double, 2>> drawn;
  for (const Mark& m : d.marks.marks)
    for (uint32_t k = 0; k < m.count; ++k) drawn.push_back({d.marks.point(m, k)[0], d.marks.point(m, k)[1]});
  ASSERT_GT(drawn.size(), 20u);
  size_t near = 0, innerTopNear = 0;
  for (const auto& q : drawn) {
    double best = 1e30;
    const TorusPoint* at = nullptr;
    for (const TorusPoint& t : truth) {
      const auto pr = cam.project(t.p);
      const double dd = std::hypot(pr.x - q[0], pr.y - q[1]);
      if (dd < best) best = dd, at = &t;
    }
    if (best > tol) continue;
    ++near;
    const Vec3d rel = at->p - Vec3d(0.5, 0.5, 0.5);
    innerTopNear += std::hypot(rel[0], rel[1]) < kR && rel[2] > 0 && rel.dot(cam.toEye(at->p)) > 0;
  }
  size_t strong = 0, found = 0;
  for (const TorusPoint& t : truth) {
    if (t.dw < set.threshold) continue;
    ++strong;
    const auto pr = cam.project(t.p);
    for (const auto& q : drawn)
      if (std::hypot(pr.x - q[0], pr.y - q[1]) < tol) {
        ++found;
        break;
      }
  }
  const double precision = double(near) / double(drawn.size()), recall = double(found) / double(std::max<size_t>(strong, 1));
  std::printf("torus at elevation 25: %zu strokes, %.0f pt (silhouettes %.0f pt); of %zu drawn points %.0f%% within 1.5 mm "
              "of the analytic suggestive contour, %zu on the inner top of the near half; %.0f%% of %zu analytic points "
              "with DwKr >= %.0f drawn\n",
              d.stats.strokes, d.stats.lengthPt, d.silhouettePt, drawn.size(), 100 * precision, innerTopNear,
              100 * recall, strong, set.threshold);
  EXPECT_GE(d.stats.strokes, 2u) << "one each side of the hole";
  EXPECT_GT(precision, 0.9);
  EXPECT_GT(recall, 0.6);
  EXPECT_GE(double(innerTopNear), 0.9 * double(near)) << "inside the ridge circle, above the plane, on the near half";
  // Both sides of the hole: points left and right of the centre.
  const double cx = cam.project(Vec3d(0.5, 0.5, 0.5)).x;
  size_t left = 0, right = 0;
  for (const auto& q : drawn) (q[0] < cx ? left : right)++;
  EXPECT_GT(left, drawn.size() / 4);
  EXPECT_GT(right, drawn.size() / 4);
}

TEST(Suggestive, ThePhantomHeadHasThemRoundItsFeatures) {
  // The head seen from the front right: eye sockets, nose, mouth and ears
  // give suggestive contours; the smooth cranium gives (next to) none.
  const Drawn d = suggestive(phantomScene("head", 96, "0.005", 10.0, 30.0));
  // The cranium is smooth and convex: the lines lie on the face, the ears
  // and the jaw's junction with the neck, below the brows (head units
  // z = 0.2, volume/phantom.cpp: eyes at z = 0.07 ± 0.07; window = (p + 1) / 2).
  const double brow = d.camera.project((Vec3d(0.0, -0.69, 0.2) + Vec3d(1.0)) * 0.5).y;
  double total = 0, onFeatures = 0;
  for (const Mark& m : d.marks.marks)
    for (uint32_t k = 1; k < m.count; ++k) {
      const auto &a = d.marks.point(m, k - 1), &b = d.marks.point(m, k);
      const double l = std::hypot(double(b[0] - a[0]), double(b[1] - a[1]));
      total += l;
      if (a[1] > brow) onFeatures += l;
    }
  std::printf("head: %zu seeds, %zu curves, %zu points (%zu kept, %zu seen), %zu strokes, %.0f pt, %.0f%% below the brows; silhouettes %.0f pt\n",
              d.stats.seeds, d.stats.curves, d.stats.points, d.stats.kept, d.stats.seenPoints, d.stats.strokes,
              d.stats.lengthPt, 100 * onFeatures / std::max(total, 1e-9), d.silhouettePt);
  EXPECT_GE(d.stats.strokes, 3u);
  EXPECT_GT(d.stats.lengthPt, 0.05 * d.silhouettePt);
  EXPECT_LT(d.stats.lengthPt, 0.6 * d.silhouettePt) << "fewer than the outlines";
  EXPECT_GT(onFeatures, 0.9 * total) << "on the face, the ears and the jaw, not the cranium";
}

TEST(Suggestive, NeedsTheVolumeMethod) {
  std::string text = phantomScene("sphere", 32, "0.03", 0.0) + "suggestive = true\nmethod = \"flies\"\n";
  test::expectBadInput([&] { parseSceneText(text, "s.toml", ""); }, {"suggestive", "method"});
  text = phantomScene("sphere", 32, "0.03", 0.0) + "suggestive = true\nsuggestive_angle = 90\n";
  test::expectBadInput([&] { parseSceneText(text, "s.toml", ""); }, {"suggestive_angle"});
}
