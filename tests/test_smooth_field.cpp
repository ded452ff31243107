// Field smoothing (thesis 5.3.2): the shared maths (rotation without trig,
// reliability, acos polynomial), the kernel agreeing with the C++ reference,
// smoothing lowering the disagreement of a noisy field and recovering the
// principal directions of a cylinder, reliability weighting, the claim that
// smoothing d1 and taking d2 = n × d1 is eq. 5.14 for both directions,
// determinism across threads, and the errors for missing fields.
//
// Curvature may not exist yet: every test fills k1, k2, rho itself.
#include <toml++/toml.h>

#include <cmath>

#include "behaviour_support.h"
#include "behaviours/behaviour.h"
#include "compute/opencl.h"
#include "core/random.h"
#include "particles/cell_grid.h"
#include "surface/smooth_field.h"
#include "test_support.h"
#include "volume/phantom.h"
#include "volume/volume.h"

using namespace vf;
using namespace vf::crossfield;

namespace {

struct SmoothRun {
  std::map<std::string, std::vector<double>> series;
  std::string report;
};

SmoothRun apply(const std::string& type, toml::table t, const Volume& vol, Swarm& s, int threads = 2) {
  const auto b = test::runBehaviour(type, std::move(t), vol, s, threads);
  return {b->series(), b->report()};
}

const Volume& phantom(PhantomShape shape) {
  static Volume sphere(makePhantom(PhantomShape::Sphere, 64));
  static Volume cylinder(makePhantom(PhantomShape::Cylinder, 64));
  return shape == PhantomShape::Sphere ? sphere : cylinder;
}

Swarm located(PhantomShape shape, double step) {
  Swarm s;
  s.name = "test";
  apply("InitIsoBruteforce", toml::table{{"iso", "127.5"}, {"step", step}}, phantom(shape), s);
  return s;
}

// t (tangent at n) turned by `angle` radians about n.
Vec3d turn(const Vec3d& t, const Vec3d& n, double angle) {
  return t * std::cos(angle) + n.cross(t) * std::sin(angle);
}

// A cylinder's around-axis direction at a fly (axis along z).
Vec3d aroundAxis(const Vec3f& n) { return tangentUnit(Vec3d(0, 0, 1).cross(Vec3d(n)), Vec3d(n), Vec3d(1, 0, 0)); }

// k1 = truth(i) turned by a per-fly random angle in [-noise, noise] degrees,
// k2 = n × k1, rho = 1.
template <class Truth>
void fillNoisyField(Swarm& s, Truth truth, double noiseDegrees, uint64_t seed = 7) {
  s.fill(s.k1, Vec3f(0.0f));
  s.fill(s.k2, Vec3f(0.0f));
  s.fill(s.rho, 1.0f);
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d n(s.normal[i]);
    const double a = (2.0 * uniform01(seed, 99, i) - 1.0) * noiseDegrees * M_PI / 180.0;
    const Vec3d k1 = turn(truth(i), n, a);
    s.k1[i] = Vec3f(k1);
    s.k2[i] = Vec3f(n.cross(k1));
  }
}

// The angle (radians) between two cross-fields at a fly: the smallest angle
// between d and one of ±e, ±(n × e).
double crossAngle(const Vec3d& d, const Vec3d& e, const Vec3d& n) {
  double c;
  closestOfCross(d, e, n, &c);
  return std::acos(std::min(1.0, c));
}

ComputeDevice* device(Session& session) {
  try {
    return acquireDevice(session, Backend::Auto);
  } catch (const Error&) {
    return nullptr;
  }
}

}  // namespace

TEST(SmoothField, RotationTakesTheNeighbourNormalToTheFlysWithoutTrig) {
  const Vec3d ni = Vec3d(0.3, -0.2, 0.9).unit(), nj = Vec3d(-0.1, 0.4, 0.8).unit();
  const Vec3d dj = tangentUnit(Vec3d(1, 0.5, 0), nj, Vec3d(0.0));
  // Eq. 5.13 with the axis of eq. 5.12 and the angle by acos and sin.
  const Vec3d w = ni.cross(nj), a = w.unit();
  const double alpha = std::acos(ni.dot(nj));
  const Vec3d literal = a * dj.dot(a) + (dj - a * dj.dot(a)) * std::cos(alpha) + dj.cross(a) * std::sin(alpha);
  const Vec3d d = rotateIntoPlane(dj, nj, ni);
  EXPECT_LT((d - literal).length(), 1e-12);
  EXPECT_LT((rotateIntoPlane(nj, nj, ni) - ni).length(), 1e-12) << "takes n_j to n_i";
  EXPECT_NEAR(d.length(), 1.0, 1e-12);
  EXPECT_NEAR(d.dot(ni), 0.0, 1e-12) << "lands in the fly's tangent plane";
  EXPECT_LT((rotateIntoPlane(dj, nj, nj) - dj).length(), 1e-15) << "identity for equal normals";
}

TEST(SmoothField, ReliabilityAndAcosPolynomial) {
  EXPECT_NEAR(fieldReliability(10.0, 0.0, 1.0), 1.0, 1e-12) << "cylinder";
  EXPECT_NEAR(fieldReliability(0.0, -10.0, 1.0), 1.0, 1e-12) << "inside of a cylinder";
  EXPECT_NEAR(fieldReliability(5.0, 5.0, 1.0), 0.0, 1e-12) << "sphere";
  EXPECT_NEAR(fieldReliability(5.0, -5.0, 1.0), 0.0, 1e-12) << "symmetric saddle";
  EXPECT_EQ(fieldReliability(0.5, 0.2, 1.0), 0.0) << "flat";
  EXPECT_NEAR(fieldReliability(3.0, 1.0, 0.1), fieldReliability(1.0, 3.0, 0.1), 1e-15) << "order";
  // s = (2/π) atan(2) for κ = (3, 1) ... ρ = 1 − |2(s − ½)|.
  EXPECT_NEAR(fieldReliability(3.0, 1.0, 0.1), 1.0 - std::abs(2.0 * (M_2_PI * std::atan(2.0) - 0.5)), 1e-12);
  double worst = 0;
  for (int k = 0; k <= 10000; ++k) worst = std::max(worst, std::abs(acosUnit(k / 10000.0) - std::acos(k / 10000.0)));
  EXPECT_LT(worst, 5e-8);
}

TEST(SmoothField, KernelAgreesWithReference) {
  Session session;
  if (!device(session)) GTEST_SKIP() << "no OpenCL device here";
  Swarm a = located(PhantomShape::Sphere, 0.015);
  fillNoisyField(a, [&](size_t i) { return tangentUnit(Vec3d(0, 0, 1).cross(Vec3d(a.normal[i])), Vec3d(a.normal[i]), Vec3d(1, 0, 0)); }, 35.0);
  for (size_t i = 0; i < a.size(); ++i) a.rho[i] = float(uniform01(3, 5, i));  // uneven weights
  Swarm b = a;
  const Volume& vol = phantom(PhantomShape::Sphere);
  SmoothRun ref = apply("SmoothField", toml::table{{"steps", 5}, {"backend", "reference"}}, vol, a);
  SmoothRun ocl = apply("SmoothField", toml::table{{"steps", 5}, {"backend", "opencl"}}, vol, b);
  EXPECT_NE(ocl.report.find("OpenCL"), std::string::npos) << ocl.report;
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, crossAngle(Vec3d(a.d1[i]), Vec3d(b.d1[i]), Vec3d(a.normal[i])));
  EXPECT_LT(worst, 1e-3) << "radians, after 5 steps, " << a.size() << " flies";
  const auto& fr = ref.series["smoothness"];
  const auto& fo = ocl.series["smoothness"];
  ASSERT_EQ(fr.size(), 6u);
  ASSERT_EQ(fo.size(), 6u);
  for (size_t k = 0; k < fr.size(); ++k) EXPECT_NEAR(fo[k], fr[k], 1e-3 * fr[k] + 1e-4) << "figure after " << k;
}

TEST(SmoothField, LowersTheDisagreementOfANoisyField) {
  // Latitude circles on the sphere plus ±40° noise; ρ = 1 everywhere.
  for (const char* backend : {"reference", "auto"}) {
    Swarm s = located(PhantomShape::Sphere, 0.015);
    fillNoisyField(s, [&](size_t i) { return tangentUnit(Vec3d(0, 0, 1).cross(Vec3d(s.normal[i])), Vec3d(s.normal[i]), Vec3d(1, 0, 0)); }, 40.0);
    SmoothRun r = apply("SmoothField", toml::table{{"steps", 20}, {"backend", backend}}, phantom(PhantomShape::Sphere), s);
    const auto& f = r.series["smoothness"];
    ASSERT_EQ(f.size(), 21u) << backend;
    EXPECT_GT(f.front(), 15.0) << backend << ": the noisy field disagrees";
    EXPECT_LT(f.back(), 0.25 * f.front()) << backend;
    for (size_t k = 1; k < f.size(); ++k) EXPECT_LT(f[k], f[k - 1]) << backend << " step " << k;
    EXPECT_NE(r.report.find("smoothness"), std::string::npos) << r.report;
    // A unit, tangent, orthogonal pair.
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d n(s.normal[i]), d1(s.d1[i]), d2(s.d2[i]);
      ASSERT_NEAR(d1.length(), 1.0, 1e-5);
      ASSERT_NEAR(d1.dot(n), 0.0, 1e-5);
      ASSERT_LT((d2 - n.cross(d1)).length(), 1e-5);
    }
  }
}

TEST(SmoothField, NoisyCylinderConvergesToAroundAndAlongTheAxis) {
  for (const char* backend : {"reference", "auto"}) {
    Swarm s = located(PhantomShape::Cylinder, 0.015);
    // ±25°: a cross-field repeats every 90°, so noise near ±45° would carry
    // no information about the true directions (at ±35° some regions lock
    // into another smooth field, a helix).
    fillNoisyField(s, [&](size_t i) { return aroundAxis(s.normal[i]); }, 25.0);
    double before = 0, after = 0, worst = 0;
    for (size_t i = 0; i < s.size(); ++i)
      before += crossAngle(Vec3d(s.k1[i]), aroundAxis(s.normal[i]), Vec3d(s.normal[i]));
    apply("SmoothField", toml::table{{"steps", 20}, {"backend", backend}}, phantom(PhantomShape::Cylinder), s);
    for (size_t i = 0; i < s.size(); ++i) {
      const double e = crossAngle(Vec3d(s.d1[i]), aroundAxis(s.normal[i]), Vec3d(s.normal[i]));
      after += e;
      worst = std::max(worst, e);
    }
    before *= 180 / M_PI / double(s.size());
    after *= 180 / M_PI / double(s.size());
    worst *= 180 / M_PI;
    EXPECT_GT(before, 10.0) << backend;
    EXPECT_LT(after, 1.5) << backend << ": mean degrees from the principal directions";
    EXPECT_LT(worst, 6.0) << backend;
  }
}

// Upper half of a cylinder with ρ = 0 and the given noise (degrees); lower
// half exact with ρ = 1.
Swarm halfReliable(double noiseDegrees) {
  Swarm s = located(PhantomShape::Cylinder, 0.015);
  fillNoisyField(s, [&](size_t i) { return aroundAxis(s.normal[i]); }, 0.0);
  for (size_t i = 0; i < s.size(); ++i)
    if (s.position[i][2] > 0.5f) {
      const double a = (2.0 * uniform01(1, 2, i) - 1.0) * noiseDegrees * M_PI / 180.0;
      s.k1[i] = Vec3f(turn(aroundAxis(s.normal[i]), Vec3d(s.normal[i]), a));
      s.rho[i] = 0.0f;
    }
  return s;
}

TEST(SmoothField, UnreliableFliesTakeTheirReliableNeighboursField) {
  // Eq. 5.14 weighs by ρ_j: a ρ = 0 fly next to a reliable one takes its
  // field in one step; one with no reliable neighbour lends and takes
  // nothing, and keeps its initial direction (the thesis's behaviour).
  Swarm s = halfReliable(180.0);
  const Swarm start = s;
  apply("SmoothField", toml::table{{"steps", 5}}, phantom(PhantomShape::Cylinder), s);
  const double radius = std::sqrt(3.0) * 0.015;
  CellGrid grid;
  grid.build(s.position, float(radius), 1);
  size_t adopted = 0, kept = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d n(s.normal[i]);
    const double e = crossAngle(Vec3d(s.d1[i]), aroundAxis(s.normal[i]), n) * 180 / M_PI;
    if (start.rho[i] > 0) {
      ASSERT_LT(e, 0.05) << "reliable fly " << i << " keeps its (already smooth) direction";
      continue;
    }
    bool reliableNeighbour = false;
    grid.forEachNear(s.position[i], [&](uint32_t j, const Vec3f& q) {
      if (j != i && (q - s.position[i]).length() < radius && start.rho[j] > 0 && n.dot(Vec3d(s.normal[j])) > 0)
        reliableNeighbour = true;
    });
    if (reliableNeighbour) {
      ASSERT_LT(e, 0.05) << "fly " << i << " at z " << s.position[i][2];
      ++adopted;
    } else {
      ASSERT_LT((Vec3d(s.d1[i]) - tangentUnit(Vec3d(start.k1[i]), n, Vec3d(0.0))).length(), 1e-6) << "fly " << i;
      ++kept;
    }
  }
  EXPECT_GT(adopted, 100u);
  EXPECT_GT(kept, 1000u);
}

TEST(SmoothField, RhoFloorSmoothsAnUnreliableRegion) {
  // A noisy ρ = 0 region is left alone by the thesis's weights; with a
  // floor its flies average among themselves (and with the reliable ones).
  auto upperError = [](const Swarm& s) {
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (s.position[i][2] > 0.55f && s.position[i][2] < 0.95f) {
        sum += crossAngle(Vec3d(s.d1[i]), aroundAxis(s.normal[i]), Vec3d(s.normal[i]));
        ++n;
      }
    return sum / double(n) * 180 / M_PI;
  };
  Swarm thesis = halfReliable(25.0), floored = thesis;
  apply("SmoothField", toml::table{{"steps", 20}}, phantom(PhantomShape::Cylinder), thesis);
  apply("SmoothField", toml::table{{"steps", 20}, {"rho_floor", 0.05}}, phantom(PhantomShape::Cylinder), floored);
  EXPECT_GT(upperError(thesis), 10.0) << "untouched: the uniform ±25° noise has a mean of 12.5°";
  EXPECT_LT(upperError(floored), 1.5);
}

TEST(SmoothField, OwnEpsilonRecomputesRhoFromTheCurvatures) {
  Swarm s = located(PhantomShape::Cylinder, 0.02);
  fillNoisyField(s, [&](size_t i) { return aroundAxis(s.normal[i]); }, 40.0);
  s.rho = SwarmField<float>();  // not needed with epsilon
  s.fill(s.kappa1, float(1.0 / 0.3));
  s.fill(s.kappa2, 0.0f);
  Swarm flat = s;
  SmoothRun r = apply("SmoothField", toml::table{{"steps", 10}, {"epsilon", 1.0}}, phantom(PhantomShape::Cylinder), s);
  EXPECT_LT(r.series["smoothness"].back(), 0.3 * r.series["smoothness"].front());
  // ε above both curvatures: flat everywhere, ρ = 0, the figure has no weight.
  SmoothRun f = apply("SmoothField", toml::table{{"steps", 2}, {"epsilon", 10.0}}, phantom(PhantomShape::Cylinder), flat);
  EXPECT_EQ(f.series["smoothness"].back(), 0.0);
  for (size_t i = 0; i < flat.size(); ++i) {
    const Vec3d n(flat.normal[i]);
    ASSERT_LT((Vec3d(flat.d1[i]) - tangentUnit(Vec3d(flat.k1[i]), n, Vec3d(0.0))).length(), 1e-6);
  }
}

// The header's claim: for an orthogonal field, eq. 5.14 applied to d1 and to
// d2 separately (each choosing among ±d'_j1, ±d'_j2) gives new directions
// with d2 = n × d1, so smoothing d1 alone loses nothing.
TEST(SmoothField, SmoothingD1IsEquation514ForBothDirections) {
  Swarm s = located(PhantomShape::Sphere, 0.02);
  fillNoisyField(s, [&](size_t i) { return tangentUnit(Vec3d(1, 0.3, 0.2).cross(Vec3d(s.normal[i])), Vec3d(s.normal[i]), Vec3d(1, 0, 0)); }, 40.0);
  for (size_t i = 0; i < s.size(); ++i) s.rho[i] = float(0.2 + 0.8 * uniform01(5, 5, i));
  const size_t n = s.size();
  std::vector<Vec3f> d1(n), d2, next;
  for (size_t i = 0; i < n; ++i) d1[i] = Vec3f(initialDirection(Vec3d(s.k1[i]), Vec3d(s.k2[i]), Vec3d(s.normal[i])));
  crossFieldSecond(s.normal, d1, d2, 1);
  SmoothFieldSettings st;
  st.radius = std::sqrt(3.0) * 0.02;
  CellGrid grid;
  grid.build(s.position, float(st.radius), 1);
  smoothFieldStepReference(st, grid, s.position, s.normal, s.rho.values, d1, next, 2);
  double worst1 = 0, worst2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3d ni(s.normal[i]);
    Vec3d out[2] = {Vec3d(d1[i]) * double(s.rho[i]), Vec3d(d2[i]) * double(s.rho[i])};
    grid.forEachNear(s.position[i], [&](uint32_t j, const Vec3f& q) {
      if (j == i || (q - s.position[i]).length() >= st.radius || ni.dot(Vec3d(s.normal[j])) <= 0) return;
      const Vec3d c1 = rotateIntoPlane(Vec3d(d1[j]), Vec3d(s.normal[j]), ni);
      const Vec3d c2 = rotateIntoPlane(Vec3d(d2[j]), Vec3d(s.normal[j]), ni);
      const Vec3d cand[4] = {c1, -c1, c2, -c2};
      for (int k = 0; k < 2; ++k) {
        const Vec3d dk = k ? Vec3d(d2[i]) : Vec3d(d1[i]);
        int best = 0;
        for (int m = 1; m < 4; ++m)
          if (dk.dot(cand[m]) > dk.dot(cand[best])) best = m;
        out[k] += cand[best] * double(s.rho[j]);
      }
    });
    const Vec3d e1 = tangentUnit(out[0], ni, Vec3d(0.0)), e2 = tangentUnit(out[1], ni, Vec3d(0.0));
    worst1 = std::max(worst1, (e1 - Vec3d(next[i])).length());
    worst2 = std::max(worst2, (e2 - ni.cross(Vec3d(next[i]))).length());
  }
  EXPECT_LT(worst1, 1e-5);
  EXPECT_LT(worst2, 1e-5);
}

TEST(SmoothField, DeterministicAcrossThreadCounts) {
  for (const char* backend : {"reference", "auto"}) {
    Swarm a = located(PhantomShape::Sphere, 0.02);
    fillNoisyField(a, [&](size_t i) { return tangentUnit(Vec3d(0, 1, 0).cross(Vec3d(a.normal[i])), Vec3d(a.normal[i]), Vec3d(1, 0, 0)); }, 40.0);
    Swarm b = a, c = a;
    const Volume& vol = phantom(PhantomShape::Sphere);
    SmoothRun ra = apply("SmoothField", toml::table{{"steps", 5}, {"backend", backend}}, vol, a, 1);
    SmoothRun rb = apply("SmoothField", toml::table{{"steps", 5}, {"backend", backend}}, vol, b, 2);
    SmoothRun rc = apply("SmoothField", toml::table{{"steps", 5}, {"backend", backend}}, vol, c, 3);
    EXPECT_EQ(ra.series, rb.series) << backend;
    EXPECT_EQ(ra.series, rc.series) << backend;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.d1[i], b.d1[i]) << backend << " fly " << i;
      ASSERT_EQ(a.d1[i], c.d1[i]) << backend << " fly " << i;
      ASSERT_EQ(a.d2[i], c.d2[i]) << backend << " fly " << i;
    }
  }
}

TEST(SmoothField, NegativeStepsRunUntilTheFigureStopsImproving) {
  Swarm s = located(PhantomShape::Cylinder, 0.02);
  fillNoisyField(s, [&](size_t i) { return aroundAxis(s.normal[i]); }, 40.0);
  SmoothRun r = apply("SmoothField", toml::table{{"steps", -1}, {"tolerance", 0.05}, {"max_steps", 100}},
                phantom(PhantomShape::Cylinder), s);
  const auto& f = r.series["smoothness"];
  ASSERT_GE(f.size(), 4u);
  EXPECT_LT(f.size(), 101u) << "stopped before the cap";
  // It stopped because the step before the last improved by less than 5 %.
  const size_t k = f.size() - 1;  // the last entry is the figure after the last step
  EXPECT_LE(f[k - 2] - f[k - 1], 0.05 * f[k - 2]);
  for (size_t j = 1; j + 1 < k; ++j) EXPECT_GT(f[j - 1] - f[j], 0.05 * f[j - 1]) << "step " << j;
  // The cap holds.
  Swarm t = located(PhantomShape::Cylinder, 0.02);
  fillNoisyField(t, [&](size_t i) { return aroundAxis(t.normal[i]); }, 40.0);
  SmoothRun capped = apply("SmoothField", toml::table{{"steps", -1}, {"tolerance", 0.0}, {"max_steps", 3}},
                     phantom(PhantomShape::Cylinder), t);
  EXPECT_EQ(capped.series["smoothness"].size(), 4u);
}

TEST(SmoothField, MissingFieldsNameTheBehaviourThatFillsThem) {
  const Volume& vol = phantom(PhantomShape::Sphere);
  Swarm s = located(PhantomShape::Sphere, 0.03);
  s.name = "bone";
  test::expectBadInput([&] { apply("SmoothField", toml::table{}, vol, s); },
                       {"swarm \"bone\"", "SmoothField needs k1", "Curvature"});
  s.fill(s.k1, Vec3f(1, 0, 0));
  test::expectBadInput([&] { apply("SmoothField", toml::table{}, vol, s); }, {"SmoothField needs rho", "Curvature"});
  test::expectBadInput([&] { apply("SmoothField", toml::table{{"epsilon", 1.0}}, vol, s); },
                       {"needs kappa1", "Curvature"});
  test::expectBadInput([&] { apply("SmoothField", toml::table{{"initialise", false}}, vol, s); },
                       {"needs d1", "SmoothField"});
  Swarm empty;
  empty.name = "none";
  test::expectBadInput([&] { apply("SmoothField", toml::table{}, vol, empty); }, {"swarm \"none\"", "needs k1"});
  empty.fill(empty.k1, Vec3f(0.0f));  // what Curvature leaves on an empty swarm
  empty.fill(empty.rho, 0.0f);
  const SmoothRun none = apply("SmoothField", toml::table{}, vol, empty);
  EXPECT_EQ(none.series.at("smoothness"), std::vector<double>{0.0}) << "an empty swarm has nothing to smooth";
  EXPECT_TRUE(empty.d1.filled());
  EXPECT_TRUE(empty.d2.filled());
  for (auto bad : {toml::table{{"steps", 0}}, toml::table{{"radius", -1.0}}, toml::table{{"backend", "gpu"}},
                   toml::table{{"tolerance", 1.5}}}) {
    test::expectBadInput([&] { apply("SmoothField", bad, vol, s); }, {"SmoothField"});
  }
}

TEST(SmoothField, ContinuesFromAnEarlierField) {
  // Two SmoothField steps of 5 with initialise = false on the second equal one of 10.
  Swarm a = located(PhantomShape::Cylinder, 0.02);
  fillNoisyField(a, [&](size_t i) { return aroundAxis(a.normal[i]); }, 40.0);
  Swarm b = a;
  const Volume& vol = phantom(PhantomShape::Cylinder);
  apply("SmoothField", toml::table{{"steps", 10}, {"backend", "reference"}}, vol, a);
  apply("SmoothField", toml::table{{"steps", 5}, {"backend", "reference"}}, vol, b);
  const SmoothRun second = apply("SmoothField", toml::table{{"steps", 5}, {"initialise", false}, {"backend", "reference"}}, vol, b);
  EXPECT_EQ(second.series.at("smoothness").size(), 6u);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double((a.d1[i] - b.d1[i]).length()));
  EXPECT_LT(worst, 1e-6);
}
