// Curvature (surface/curvature, lib/volume/blurred_volume, the Curvature
// behaviour): the blur against a brute-force convolution and its cache; the
// B-spline derivatives on polynomials; eqs 5.10 and 5.11; Kindlmann's
// curvature on the analytic phantoms (sphere, cylinder, torus) against their
// exact curvatures and directions; the behaviour's fields, errors and thread
// independence. CurvatureAccuracy.Table prints the error table of
// docs/curvature.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include <openvdb/math/Mat3.h>
#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "surface/curvature.h"
#include "behaviour_support.h"
#include "test_support.h"
#include "volume/blurred_volume.h"
#include "volume/phantom.h"
#include "volume/volume.h"

using namespace vf;

namespace {

Swarm locate(const Volume& vol, double step, int threads = 2) {
  Swarm s;
  s.name = "shape";
  test::runBehaviour("InitIsoBruteforce", toml::table{{"iso", "127.5"}, {"step", step}}, vol, s, threads, "test",
                     "bruteforce");
  return s;
}

// In `session` when given (its blur cache), else in a session of its own.
std::unique_ptr<Behaviour> runCurvature(Swarm& s, const Volume& vol, toml::table t, int threads = 2,
                                        Session* session = nullptr) {
  return test::runBehaviour("Curvature", std::move(t), vol, s, threads, "scene.toml",
                            "swarm \"shape\" script step 2 (Curvature)", session);
}

VoxelData denseData(std::array<size_t, 3> dims, const std::vector<float>& values, Vec3d spacing = Vec3d(1.0)) {
  VoxelData d;
  d.dims = dims;
  d.spacing = spacing;
  d.type = ScalarType::Float32;
  d.values = values;
  d.formatRange = {0.0, 1.0};
  return d;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

// Errors of the measured curvatures at a phantom's flies: κ1 relative to the
// exact κ1, κ2 relative to the exact κ1 as well (κ2 is 0 on the cylinder).
struct ShapeErrors {
  std::vector<double> e1, e2, absS;
  std::vector<double> k2AlongAxis, k1AlongAxis;  // cylinder: |k·z|; torus: |k·φ|
  size_t flies = 0;
  double medianError() const { return std::max(quantile(e1, 0.5), quantile(e2, 0.5)); }
  double p95Error() const { return std::max(quantile(e1, 0.95), quantile(e2, 0.95)); }
};

struct Phantom {
  PhantomShape shape;
  int size;
  Volume volume;
  AnalyticShape geometry;
  Swarm flies;
  Phantom(PhantomShape s, int n, double stepVoxels = 1.0)
      : shape(s), size(n), volume(makePhantom(s, n)), geometry(analyticShape(s, n)),
        flies(locate(volume, stepVoxels / double(n - 1))) {}
};

ShapeErrors measure(const Phantom& ph, double sigma) {
  Session session;
  const CurvatureField field(session, ph.volume, sigma, 2);
  ShapeErrors out;
  for (size_t i = 0; i < ph.flies.size(); ++i) {
    const Vec3d p(ph.flies.position[i]);
    const Vec3d q = p - ph.geometry.centre;
    // The cylinder runs through the volume; keep away from its open ends.
    if (ph.shape == PhantomShape::Cylinder && (p[2] < 0.1 || p[2] > 0.9)) continue;
    const auto exact = principalCurvatures(ph.shape, ph.geometry, p);
    const CurvatureData c = field.at(p, Vec3d(ph.flies.normal[i]), 1.0);
    out.e1.push_back(std::abs(c.kappa1 - exact[0]) / exact[0]);
    out.e2.push_back(std::abs(c.kappa2 - exact[1]) / exact[0]);
    out.absS.push_back(std::abs(c.shapeIndex));
    Vec3d axis(0, 0, 1);
    if (ph.shape == PhantomShape::Torus) {
      axis = Vec3d(-q[1], q[0], 0.0);  // φ: along the tube
      axis.normalize();
    }
    out.k1AlongAxis.push_back(std::abs(c.k1.dot(axis)));
    out.k2AlongAxis.push_back(std::abs(c.k2.dot(axis)));
    ++out.flies;
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------ blur

TEST(BlurredVolume, MatchesBruteForceConvolutionWithEdgeClamp) {
  const std::array<size_t, 3> dims{13, 9, 7};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> v(dims[0] * dims[1] * dims[2]);
  for (auto& x : v) x = u(rng);
  const std::array<double, 3> sigma{1.3, 0.8, 2.0};
  const auto blurred = gaussianBlurDense(v.data(), dims, sigma, 3);
  std::array<std::vector<float>, 3> w;
  for (int a = 0; a < 3; ++a) w[size_t(a)] = gaussianTaps(sigma[size_t(a)]);
  auto at = [&](long i, long j, long k) {
    i = std::clamp(i, 0L, long(dims[0]) - 1);
    j = std::clamp(j, 0L, long(dims[1]) - 1);
    k = std::clamp(k, 0L, long(dims[2]) - 1);
    return double(v[size_t(i) + dims[0] * (size_t(j) + dims[1] * size_t(k))]);
  };
  double worst = 0.0;
  for (long k = 0; k < long(dims[2]); ++k)
    for (long j = 0; j < long(dims[1]); ++j)
      for (long i = 0; i < long(dims[0]); ++i) {
        double sum = 0.0;
        const long rx = long(w[0].size()) - 1, ry = long(w[1].size()) - 1, rz = long(w[2].size()) - 1;
        for (long c = -rz; c <= rz; ++c)
          for (long b = -ry; b <= ry; ++b)
            for (long a = -rx; a <= rx; ++a)
              sum += double(w[0][size_t(std::abs(a))]) * w[1][size_t(std::abs(b))] * w[2][size_t(std::abs(c))] *
                     at(i + a, j + b, k + c);
        worst = std::max(worst, std::abs(sum - blurred[size_t(i) + dims[0] * (size_t(j) + dims[1] * size_t(k))]));
      }
  EXPECT_LT(worst, 1e-5);
  // Thread count never changes a bit.
  EXPECT_EQ(blurred, gaussianBlurDense(v.data(), dims, sigma, 1));
}

TEST(BlurredVolume, TapsAndPhysicalIsotropy) {
  auto w = gaussianTaps(1.5);
  ASSERT_EQ(w.size(), 6u);  // radius ceil(3σ) = 5
  double sum = w[0];
  for (size_t t = 1; t < w.size(); ++t) sum += 2.0 * w[t];
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_EQ(gaussianTaps(0.0), std::vector<float>{1.0f});
  // A constant volume stays constant (edge replication, normalised taps).
  Volume flat(denseData({8, 8, 4}, std::vector<float>(256, 0.25f), Vec3d(1.0, 1.0, 2.0)));
  BlurredVolume b(flat, 2.0, 1);
  EXPECT_DOUBLE_EQ(b.axisSigma()[0], 2.0);
  EXPECT_DOUBLE_EQ(b.axisSigma()[2], 1.0);  // σ in voxels of the finest axis
  for (size_t i = 0; i < 256; ++i) ASSERT_NEAR(b.data()[i], 0.25f, 1e-6f);
  BlurredVolume none(flat, 0.0);
  EXPECT_EQ(none.data(), flat.dense().data());  // σ = 0 views the volume
  test::expectBadInput([&] { BlurredVolume bad(flat, -1.0); }, {"σ = -1", "zero (no blur) or positive"});
}

TEST(BlurredVolume, CacheReturnsTheSameCopyPerVolumeAndScale) {
  Session session;
  auto vol = std::make_unique<Volume>(makePhantom(PhantomShape::Sphere, 24));
  bool computed = false;
  auto a = blurredVolume(session, *vol, 1.5, 2, &computed);
  EXPECT_TRUE(computed);
  auto b = blurredVolume(session, *vol, 1.5, 2, &computed);
  EXPECT_FALSE(computed);
  EXPECT_EQ(a.get(), b.get());
  auto c = blurredVolume(session, *vol, 2.0, 2, &computed);
  EXPECT_TRUE(computed);
  EXPECT_NE(a.get(), c.get());
  Volume other(makePhantom(PhantomShape::Sphere, 24));
  EXPECT_NE(blurredVolume(session, other, 1.5).get(), a.get());  // a different volume, same values
  EXPECT_EQ(blurCacheSize(session), 3u);
  // Moving the volume keeps its identity and its cache entries.
  Volume moved(std::move(*vol));
  EXPECT_EQ(blurredVolume(session, moved, 1.5).get(), a.get());
  vol.reset();
  EXPECT_EQ(blurCacheSize(session), 3u);
  {
    Volume gone(std::move(moved));
  }
  EXPECT_EQ(blurCacheSize(session), 1u) << "entries of a destroyed volume are dropped";
  EXPECT_NEAR(a->data()[0], 0.0f, 1e-6f) << "held copies stay valid";
  // Concurrent first calls blur once and all get the same copy.
  clearBlurCache(session);
  std::vector<const BlurredVolume*> seen(4);
  std::vector<int> did(4);
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] {
      bool comp = false;
      seen[size_t(t)] = blurredVolume(session, other, 3.0, 1, &comp).get();
      did[size_t(t)] = comp;
    });
  for (auto& th : pool) th.join();
  EXPECT_EQ(did[0] + did[1] + did[2] + did[3], 1);
  for (int t = 1; t < 4; ++t) EXPECT_EQ(seen[size_t(t)], seen[0]);
  Session elsewhere;
  EXPECT_NE(blurredVolume(elsewhere, other, 3.0, 1).get(), seen[0]) << "sessions share no cache";
  session.release();
  EXPECT_EQ(blurCacheSize(session), 0u);
}

// ------------------------------------------------------------ derivatives

TEST(CurvatureField, BSplineDerivativesAreExactOnQuadratics) {
  // The cubic B-spline reproduces quadratics up to a constant, so its
  // gradient and Hessian are exact; spacing (1, 2, 1.5) checks the window
  // scaling.
  const std::array<size_t, 3> dims{12, 10, 11};
  const Vec3d sp(1.0, 2.0, 1.5);
  std::vector<float> v(dims[0] * dims[1] * dims[2]);
  auto f = [](double x, double y, double z) {
    return 0.01 * x * x - 0.02 * y * y + 0.015 * z * z + 0.01 * x * y - 0.005 * y * z + 0.02 * x * z + 0.1 * x;
  };
  for (size_t k = 0; k < dims[2]; ++k)
    for (size_t j = 0; j < dims[1]; ++j)
      for (size_t i = 0; i < dims[0]; ++i) v[i + dims[0] * (j + dims[1] * k)] = float(f(double(i), double(j), double(k)));
  Volume vol(denseData(dims, v, sp));
  Session session;
  const CurvatureField field(session, vol, 0.0);
  const Vec3d idx(5.3, 4.6, 5.1);
  const FieldDerivatives d = field.derivatives(vol.indexToWindow(idx));
  const Vec3d s(1.0 / vol.voxelInWindow()[0], 1.0 / vol.voxelInWindow()[1], 1.0 / vol.voxelInWindow()[2]);
  const double x = idx[0], y = idx[1], z = idx[2];
  const Vec3d g(0.02 * x + 0.01 * y + 0.02 * z + 0.1, -0.04 * y + 0.01 * x - 0.005 * z, 0.03 * z - 0.005 * y + 0.02 * x);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.gradient[a], g[a] * s[a], 1e-4 * s[a]) << a;
  const double h[3][3] = {{0.02, 0.01, 0.02}, {0.01, -0.04, -0.005}, {0.02, -0.005, 0.03}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(d.hessian(a, b), h[a][b] * s[a] * s[b], 1e-4 * s[a] * s[b]) << a << b;
  EXPECT_NEAR(d.value, f(x, y, z), 0.05);  // + the B-spline's constant offset
  // Far outside: edge values everywhere, so the field is flat.
  const FieldDerivatives out = field.derivatives(Vec3d(-5.0, 0.5, 0.5));
  EXPECT_EQ(out.gradient[0], 0.0);
  EXPECT_TRUE(std::isfinite(field.derivatives(Vec3d(1e30, -1e30, 0.5)).value));
}

// ---------------------------------------------------------- eqs 5.10, 5.11

TEST(Curvature, ShapeIndexAndReliabilityFollowTheThesis) {
  EXPECT_DOUBLE_EQ(shapeIndex(2.0, 2.0), -1.0);  // convex cap (sphere)
  EXPECT_DOUBLE_EQ(shapeIndex(2.0, 0.0), -0.5);  // convex ridge (cylinder)
  EXPECT_DOUBLE_EQ(shapeIndex(2.0, -2.0), 0.0);  // symmetric saddle
  EXPECT_DOUBLE_EQ(shapeIndex(0.0, -2.0), 0.5);  // rut
  EXPECT_DOUBLE_EQ(shapeIndex(-2.0, -2.0), 1.0);  // cup
  EXPECT_DOUBLE_EQ(shapeIndex(0.0, 0.0), 0.0);
  // Literally eq 5.10 off the umbilic.
  const double k1 = 3.0, k2 = 1.0;
  EXPECT_NEAR(shapeIndex(k1, k2), 2.0 / M_PI * std::atan((k2 + k1) / (k2 - k1)), 1e-12);
  EXPECT_DOUBLE_EQ(fieldReliability(5.0, 0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(fieldReliability(5.0, 5.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(fieldReliability(0.5, 0.1, 1.0), 0.0);  // flat: both below ε
  EXPECT_NEAR(fieldReliability(3.0, 1.0, 1.0), 1.0 - std::abs(2.0 * (std::abs(shapeIndex(3.0, 1.0)) - 0.5)), 1e-12);
}

TEST(Curvature, KindlmannOnAnAnalyticSphereFieldAndEigenanalysis) {
  // f = -|x| (bright inside): at x = r e, g = -e, H = -(I - e eᵀ)/r.
  const double r = 0.25;
  Vec3d e(1.0, 2.0, -0.5);
  e.normalize();
  const Vec3d g = -e;
  Mat3d h = Mat3d::identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) -= e[i] * e[j];
  h *= -1.0 / r;
  const CurvatureData c = curvatureFromDerivatives(g, h, 1.0);
  EXPECT_TRUE(c.valid);
  EXPECT_NEAR(c.kappa1, 1.0 / r, 1e-12);
  EXPECT_NEAR(c.kappa2, 1.0 / r, 1e-12);
  EXPECT_DOUBLE_EQ(std::abs(c.shapeIndex), 1.0);
  // A saddle-ish tensor: the 2x2 tangent solution agrees with OpenVDB's
  // Jacobi on the full geometry tensor (whose third eigenvalue is 0 along n).
  Mat3d h2(0.3, 0.1, -0.2, 0.1, -0.5, 0.05, -0.2, 0.05, 0.4);
  const Vec3d g2(0.2, -0.7, 0.4);
  const CurvatureData s = curvatureFromDerivatives(g2, h2, 0.0);
  Mat3d q;
  Vec3d ev;
  ASSERT_TRUE(openvdb::math::diagonalizeSymmetricMatrix(geometryTensor(g2, h2), q, ev));
  Vec3d n = -g2;
  n.normalize();
  std::vector<std::pair<double, Vec3d>> tangent;
  for (int i = 0; i < 3; ++i) {
    const Vec3d col(q(0, i), q(1, i), q(2, i));
    if (std::abs(col.dot(n)) < 0.5) tangent.push_back({ev[i], col});
  }
  ASSERT_EQ(tangent.size(), 2u);
  std::sort(tangent.begin(), tangent.end(), [](auto& a, auto& b) { return a.first > b.first; });
  EXPECT_NEAR(s.kappa1, tangent[0].first, 1e-9);
  EXPECT_NEAR(s.kappa2, tangent[1].first, 1e-9);
  EXPECT_NEAR(std::abs(s.k1.dot(tangent[0].second)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(s.k2.dot(tangent[1].second)), 1.0, 1e-6);
  EXPECT_NEAR(s.k1.dot(n), 0.0, 1e-12);
  EXPECT_NEAR(s.k1.cross(s.k2).dot(n), 1.0, 1e-12) << "(k1, k2, n) right-handed";
  // Directions projected into another tangent plane stay unit and tangent.
  Vec3d m = n + Vec3d(0.1, 0.0, 0.05);
  m.normalize();
  const CurvatureData t = curvatureFromDerivatives(g2, h2, 0.0, &m);
  EXPECT_NEAR(t.k1.dot(m), 0.0, 1e-12);
  EXPECT_NEAR(t.k2.dot(m), 0.0, 1e-12);
  EXPECT_NEAR(t.k1.length(), 1.0, 1e-12);
  EXPECT_NEAR(t.k1.dot(s.k1), 1.0, 0.02);
  // No gradient: undefined, zeros.
  const CurvatureData z = curvatureFromDerivatives(Vec3d(0.0), h2, 1.0, &m);
  EXPECT_FALSE(z.valid);
  EXPECT_EQ(z.kappa1, 0.0);
  EXPECT_EQ(z.rho, 0.0);
  EXPECT_NEAR(z.k1.dot(m), 0.0, 1e-12);
}

// ------------------------------------------------------------ phantoms

TEST(CurvatureAccuracy, SphereCylinderTorusAtTheDefaultBlur) {
  for (PhantomShape shape : {PhantomShape::Sphere, PhantomShape::Cylinder, PhantomShape::Torus}) {
    const Phantom ph(shape, 80);
    const ShapeErrors e = measure(ph, 1.5);
    SCOPED_TRACE(phantomShapeName(shape));
    ASSERT_GT(e.flies, 1000u);
    EXPECT_LT(e.medianError(), 0.02);
    EXPECT_LT(e.p95Error(), 0.05);
    if (shape == PhantomShape::Sphere) {
      EXPECT_GT(quantile(e.absS, 0.05), 0.95);
    }
    if (shape == PhantomShape::Cylinder) {
      EXPECT_NEAR(quantile(e.absS, 0.5), 0.5, 0.01);
      // k1 goes around the axis, k2 along it.
      EXPECT_GT(quantile(e.k2AlongAxis, 0.05), 0.99);
      EXPECT_LT(quantile(e.k1AlongAxis, 0.95), 0.1);
    }
    if (shape == PhantomShape::Torus) {
      // k2 runs along the tube (around the torus axis), k1 across it.
      EXPECT_GT(quantile(e.k2AlongAxis, 0.05), 0.98);
      EXPECT_LT(quantile(e.k1AlongAxis, 0.95), 0.15);
    }
  }
}

TEST(CurvatureAccuracy, Table) {
  // shape x blur: median and 95th-percentile error (κ1 and κ2, relative to
  // the exact κ1) at the flies of a brute-force location (Δx = 2 voxels), on
  // 80³ phantoms (sphere R 27.7 voxels, cylinder R 23.7, torus tube r 9.5)
  // and 48³ ones (16.5, 14.1, 5.6): the blur's bias on small radii.
  const double sigmas[] = {0.0, 0.5, 1.0, 1.5, 2.0, 3.0};
  std::printf("curvature error, %% of κ1 (median / 95th percentile):\n");
  std::printf("%-13s %-6s", "shape", "flies");
  for (double s : sigmas) std::printf("   σ=%-8.1f", s);
  std::printf("\n");
  for (int size : {80, 48}) {
    for (PhantomShape shape : {PhantomShape::Sphere, PhantomShape::Cylinder, PhantomShape::Torus}) {
      const Phantom ph(shape, size, 2.0);
      std::vector<double> med, p95;
      size_t flies = 0;
      std::string row;
      for (double s : sigmas) {
        const ShapeErrors e = measure(ph, s);
        flies = e.flies;
        char cell[32];
        std::snprintf(cell, sizeof cell, "  %5.2f / %5.2f", 100.0 * e.medianError(), 100.0 * e.p95Error());
        row += cell;
        med.push_back(e.medianError());
        p95.push_back(e.p95Error());
      }
      const std::string name = std::string(phantomShapeName(shape)) + " " + std::to_string(size);
      std::printf("%-13s %-6zu%s\n", name.c_str(), flies, row.c_str());
      // Blurring helps against the 8-bit quantisation up to the default,
      // which keeps within 5% (95th percentile) where the smallest radius
      // is at least 6σ; the 48³ torus's tube (5.6 voxels) shows the bias.
      EXPECT_LT(med[3], med[0]) << name;
      const double smallest = ph.geometry.radius * double(size - 1);
      EXPECT_LT(p95[3], smallest >= 6.0 * 1.5 ? 0.05 : 0.06) << name;
    }
  }
}

// ------------------------------------------------------------ behaviour

TEST(CurvatureBehaviour, FillsTheFieldsAndReports) {
  const Phantom ph(PhantomShape::Cylinder, 48, 1.5);
  Swarm s = ph.flies;
  Session session;
  test::expectBadInput([&] { s.require("k1", "SmoothField"); }, {"SmoothField needs k1", "Curvature"});
  auto b = runCurvature(s, ph.volume, toml::table{{"scale", 1.5}, {"epsilon", 0.5}}, 2, &session);
  for (const char* f : {"k1", "k2", "kappa1", "kappa2", "rho"}) EXPECT_NO_THROW(s.require(f, "SmoothField")) << f;
  EXPECT_TRUE(b->done());
  const std::string r = b->report();
  EXPECT_NE(r.find("σ=1.5 voxels"), std::string::npos) << r;
  EXPECT_NE(r.find("median κ1"), std::string::npos) << r;
  EXPECT_NE(r.find(" s, "), std::string::npos) << "the first run blurs and times it: " << r;
  EXPECT_EQ(r.find("blur cached"), std::string::npos) << r;
  size_t ok = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d n(s.normal[i]), k1(s.k1[i]), k2(s.k2[i]);
    EXPECT_NEAR(k1.length(), 1.0, 1e-5);
    EXPECT_NEAR(k1.dot(n), 0.0, 1e-5);
    EXPECT_NEAR(k2.dot(n), 0.0, 1e-5);
    EXPECT_GE(s.kappa1[i], s.kappa2[i]);
    ok += std::abs(s.kappa1[i] * 0.3 - 1.0) < 0.05 && std::abs(s.rho[i] - 1.0) < 0.1;
  }
  EXPECT_GT(double(ok), 0.9 * double(s.size())) << "κ1 = 1/R and ρ ≈ 1 on the cylinder";
  // Positions and normals are untouched.
  EXPECT_EQ(s.position, ph.flies.position);
  EXPECT_EQ(s.normal, ph.flies.normal);
  // The second run at the same scale finds the blur cached.
  Swarm again = ph.flies;
  auto b2 = runCurvature(again, ph.volume, toml::table{{"scale", 1.5}, {"epsilon", 0.5}}, 2, &session);
  EXPECT_NE(b2->report().find("blur cached"), std::string::npos) << b2->report();
}

TEST(CurvatureBehaviour, RejectsBadParameters) {
  auto build = [](toml::table t) {
    Params p(&t, "scene.toml", "swarm \"s\" script step 2");
    makeBehaviour("Curvature", p);
  };
  test::expectBadInput([&] { build(toml::table{{"scale", -1.0}}); }, {"scene.toml", "'scale' must be zero"});
  test::expectBadInput([&] { build(toml::table{{"epsilon", -1.0}}); }, {"'epsilon' must be zero or positive"});
  test::expectBadInput([&] { build(toml::table{{"scael", 1.0}}); }, {"unknown key 'scael'", "scale, epsilon"});
}

TEST(CurvatureBehaviour, IndependentOfThreadCount) {
  const Phantom ph(PhantomShape::Torus, 40, 1.5);
  Swarm a = ph.flies, b = ph.flies, c = ph.flies;
  // Each run in its own session: the blur itself is recomputed on more threads.
  runCurvature(a, ph.volume, {}, 1);
  runCurvature(b, ph.volume, {}, 2);
  runCurvature(c, ph.volume, {}, 5);
  EXPECT_EQ(a.kappa1.values, b.kappa1.values);
  EXPECT_EQ(a.kappa1.values, c.kappa1.values);
  EXPECT_EQ(a.kappa2.values, c.kappa2.values);
  EXPECT_EQ(a.k1.values, c.k1.values);
  EXPECT_EQ(a.k2.values, c.k2.values);
  EXPECT_EQ(a.rho.values, c.rho.values);
}
