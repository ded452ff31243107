// Redistribution (thesis 4.2): the OpenCL kernels agree with their C++
// references; DistributeFloaters lowers the energy, keeps flies on the
// surface and makes them even; results never depend on thread count.
#include <toml++/toml.h>

#include "behaviour_support.h"
#include "compute/opencl.h"
#include "particles/cell_grid.h"
#include "particles/floaters.h"
#include "particles/random_walk.h"
#include "particles/quality.h"
#include "behaviours/behaviour.h"
#include "test_support.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"

using namespace vf;

namespace {

struct BehaviourRun {
  Swarm swarm;
  std::map<std::string, std::vector<double>> series;
};

void apply(const std::string& type, toml::table t, const Volume& vol, Swarm& s, int threads = 2,
           BehaviourRun* out = nullptr) {
  const auto b = test::runBehaviour(type, std::move(t), vol, s, threads);
  if (out) out->series = b->series();
}

// The thesis's brute-force start, unjittered: what redistribution is
// measured from.
Swarm located(const Volume& vol, double step, const std::string& iso = "127.5") {
  Swarm s;
  apply("InitIsoBruteforce", toml::table{{"iso", iso}, {"step", step}, {"jitter", 0.0}}, vol, s);
  return s;
}

ComputeDevice* deviceOrSkip(Session& session) {
  std::string why;
  ComputeDevice* d = nullptr;
  try {
    d = acquireDevice(session, Backend::Auto);
  } catch (const Error&) {
  }
  return d;
}

const Volume& sphere() {
  static Volume v(makePhantom(PhantomShape::Sphere, 64));
  return v;
}

// What the floater kernel-versus-reference tests step: flies located at
// step 0.015 on the sphere, and their settings.
struct FloaterCase {
  const Volume& vol;
  Swarm s;
  FloaterSettings fs;
};

FloaterCase floaterCase() {
  FloaterCase c{sphere(), located(sphere(), 0.015), {}};
  c.fs.sigma = std::sqrt(3.0) * 0.015;
  c.fs.maxStep = 0.25 * c.fs.sigma;
  c.fs.iso = 0.5;
  return c;
}

// How far the two paths' flies ended apart, at most.
double worstDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double((a[i] - b[i]).length()));
  return worst;
}

// The kernel tests need a device; without one they are skipped.
#define VF_DEVICE_OR_SKIP(session, dev)            \
  Session session;                                 \
  ComputeDevice* dev = deviceOrSkip(session);      \
  if (!dev) GTEST_SKIP() << "no OpenCL device here"

}  // namespace

TEST(Redistribution, FloaterKernelAgreesWithReference) {
  VF_DEVICE_OR_SKIP(session, dev);
  auto&& [vol, s, fs] = floaterCase();
  CellGrid grid;
  grid.build(s.position, float(fs.sigma), 2);
  std::vector<Vec3f> pr, nr, pc, nc;
  auto ref = floatersStepReference(fs, vol, grid, s.position, s.normal, pr, nr, 2);
  auto ocl = floatersStepOpenCL(*dev, fs, vol, grid, s.position, s.normal, pc, nc);
  ASSERT_EQ(pr.size(), pc.size());
  // Float kernel vs double reference: agree to a thousandth of a voxel.
  EXPECT_LT(worstDistance(pr, pc), 1e-3 * vol.meanVoxelInWindow());
  EXPECT_NEAR(ocl.energy, ref.energy, 1e-4 * ref.energy);
  EXPECT_NEAR(ocl.meanMotion, ref.meanMotion, 1e-3 * ref.meanMotion);
}

// The adaptive schedule: two steps, so the second step's gains come from the
// first step's per-fly energies, on both paths from the same state.
TEST(Redistribution, AdaptiveFloaterKernelAgreesWithReference) {
  VF_DEVICE_OR_SKIP(session, dev);
  auto&& [vol, s, fs] = floaterCase();
  FloaterAdaptive a;
  a.reset(s.size(), 0.5f);
  CellGrid grid;
  grid.build(s.position, float(fs.sigma), 2);
  std::vector<Vec3f> p1, n1;
  floatersStepReference(fs, vol, grid, s.position, s.normal, p1, n1, 2, &a);
  for (float g : a.gain) ASSERT_FLOAT_EQ(g, 0.6f);  // every energy fell from +inf: × grow
  grid.build(p1, float(fs.sigma), 2);
  FloaterAdaptive ar = a, ac = a;
  std::vector<Vec3f> pr, nr, pc, nc;
  floatersStepReference(fs, vol, grid, p1, n1, pr, nr, 2, &ar);
  floatersStepOpenCL(*dev, fs, vol, grid, p1, n1, pc, nc, &ac);
  size_t gainsDiffer = 0, shrunk = 0;
  double worst = 0;
  for (size_t i = 0; i < pr.size(); ++i) {
    gainsDiffer += ar.gain[i] != ac.gain[i];
    shrunk += ar.gain[i] < 0.6f;
    if (ar.gain[i] == ac.gain[i]) worst = std::max(worst, double((pr[i] - pc[i]).length()));
    EXPECT_NEAR(ar.energy[i], ac.energy[i], 1e-4 * std::max(1.0f, ar.energy[i]));
  }
  EXPECT_GT(shrunk, 0u) << "some energies should rise";
  // Float and double may part on a fly whose energy changed by about the
  // 10⁻⁴ margin; none do on this sphere, allow one in ten thousand.
  EXPECT_LE(gainsDiffer, pr.size() / 10000);
  EXPECT_LT(worst, 1e-3 * vol.meanVoxelInWindow());
}

// More adaptive steps keep lowering the energy (the annealed schedule's rate
// is 0.5·0.95^k, 0.003 after 100 steps: it stops moving instead).
TEST(Redistribution, AdaptiveScheduleKeepsLoweringTheEnergy) {
  const Volume& vol = sphere();
  BehaviourRun a25, a100;
  Swarm s25 = located(vol, 0.015), s100 = s25;
  apply("DistributeFloaters", toml::table{{"steps", 25}, {"schedule", "adaptive"}}, vol, s25, 2, &a25);
  apply("DistributeFloaters", toml::table{{"steps", 100}, {"schedule", "adaptive"}}, vol, s100, 2, &a100);
  const auto& e = a100.series["energy"];
  ASSERT_EQ(e.size(), 100u);
  EXPECT_LT(e[99], e[24]);
  EXPECT_LE(measureSwarm(s100, vol, 0.5, 2).nnCv, measureSwarm(s25, vol, 0.5, 2).nnCv + 1e-3);
}

TEST(Redistribution, RandomWalkKernelAgreesWithReference) {
  VF_DEVICE_OR_SKIP(session, dev);
  const Volume& vol = sphere();
  Swarm s = located(vol, 0.02);
  RandomWalkSettings rs;
  rs.maxStep = 0.01;
  rs.iso = 0.5;
  rs.seed = 3;
  rs.stream = 11;
  std::vector<Vec3f> pr, nr, pc, nc;
  double mr = randomStepReference(rs, vol, s.position, s.normal, pr, nr, 2);
  double mc = randomStepOpenCL(*dev, rs, vol, s.position, s.normal, pc, nc);
  ASSERT_EQ(pr.size(), pc.size());
  EXPECT_LT(worstDistance(pr, pc), 1e-3 * vol.meanVoxelInWindow());
  EXPECT_NEAR(mc, mr, 1e-3 * mr);
}

TEST(Redistribution, FloatersLowerEnergyStayOnTheSphereAndEvenOut) {
  const Volume& vol = sphere();
  AnalyticShape shape = analyticShape(PhantomShape::Sphere, 64);
  for (const char* backend : {"reference", "auto"}) {
    Swarm s = located(vol, 0.015);
    SwarmQuality before = measureSwarm(s, vol, 0.5, 2);
    BehaviourRun r;
    apply("DistributeFloaters", toml::table{{"steps", 25}, {"backend", backend}}, vol, s, 2, &r);
    const auto& e = r.series["energy"];
    ASSERT_EQ(e.size(), 25u);
    EXPECT_LT(e.back(), 0.2 * e.front()) << backend;
    for (size_t k = 1; k < e.size(); ++k) EXPECT_LT(e[k], e[0]) << backend << " step " << k;
    SwarmQuality after = measureSwarm(s, vol, 0.5, 2);
    double worst = 0;
    for (const auto& p : s.position)
      worst = std::max(worst, std::abs(analyticSignedDistance(PhantomShape::Sphere, shape, Vec3d(p))));
    EXPECT_LT(worst / vol.meanVoxelInWindow(), 0.1) << backend << ": |r - R| in voxels";
    EXPECT_GT(before.nnCv, 0.4) << "brute force leaves clusters";
    EXPECT_LT(after.nnCv, 0.15) << backend;
    EXPECT_LT(after.surfaceErrorMean, 0.1);
  }
}

TEST(Redistribution, DeterministicAndIndependentOfThreads) {
  const Volume& vol = sphere();
  for (const char* backend : {"reference", "auto"})
    for (const char* type : {"DistributeFloaters", "DistributeRandom"}) {
      Swarm a = located(vol, 0.02), b = a, c = a;
      apply(type, toml::table{{"steps", 5}, {"backend", backend}}, vol, a, 1);
      apply(type, toml::table{{"steps", 5}, {"backend", backend}}, vol, b, 2);
      apply(type, toml::table{{"steps", 5}, {"backend", backend}}, vol, c, 2);
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.position[i], b.position[i]) << type << " " << backend << " fly " << i;
        ASSERT_EQ(b.position[i], c.position[i]) << type << " " << backend << " fly " << i;
      }
    }
}

TEST(Redistribution, RandomWalkBreaksTheLatticeButStaysOnTheSurface) {
  const Volume& vol = sphere();
  AnalyticShape shape = analyticShape(PhantomShape::Sphere, 64);
  Swarm s = located(vol, 0.02), start = s;
  apply("DistributeRandom", toml::table{{"steps", 10}}, vol, s);
  double moved = 0, worst = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    moved += (s.position[i] - start.position[i]).length();
    worst = std::max(worst, std::abs(analyticSignedDistance(PhantomShape::Sphere, shape, Vec3d(s.position[i]))));
  }
  EXPECT_GT(moved / double(s.size()), 0.005);
  EXPECT_LT(worst / vol.meanVoxelInWindow(), 0.1);
}

TEST(Redistribution, HillclimberFindsTheSphereFromRandomStarts) {
  const Volume& vol = sphere();
  AnalyticShape shape = analyticShape(PhantomShape::Sphere, 64);
  Swarm s;
  apply("InitRandomPositions", toml::table{{"count", 2000}}, vol, s);
  apply("FindIsoHillclimber", toml::table{{"iso", 127.5}, {"max_steps", 100}}, vol, s);
  // Starts in the flat inside or outside of the shape cannot find it; the
  // rest converge onto the surface.
  EXPECT_GT(s.size(), 100u);
  EXPECT_LT(s.size(), 2000u);
  for (const auto& p : s.position)
    EXPECT_LT(std::abs(analyticSignedDistance(PhantomShape::Sphere, shape, Vec3d(p))) / vol.meanVoxelInWindow(), 0.1);
  Swarm kept;
  apply("InitRandomPositions", toml::table{{"count", 2000}}, vol, kept);
  apply("FindIsoHillclimber", toml::table{{"iso", 127.5}, {"max_steps", 100}, {"remove_stuck", false}}, vol, kept);
  EXPECT_EQ(kept.size(), 2000u);
}

TEST(Redistribution, BadParametersAreClearErrors) {
  const Volume& vol = sphere();
  auto build = [&](const std::string& type, toml::table t) {
    Params p(&t, "scene.toml", "swarm \"s\" script step 2");
    makeBehaviour(type, p)->prepare(vol, ResourceLimits{});
  };
  test::expectBadInput([&] { build("DistributeFloaters", toml::table{{"sigma", -0.1}}); }, {"scene.toml", "'sigma' must be positive"});
  test::expectBadInput([&] { build("DistributeFloaters", toml::table{{"steps", 0}}); }, {"'steps' must not be 0"});
  test::expectBadInput([&] { build("DistributeFloaters", toml::table{{"iso", 400}}); }, {"outside the data range"});
  test::expectBadInput([&] { build("DistributeFloaters", toml::table{{"backend", "cuda"}}); }, {"backend", "cuda"});
  test::expectBadInput([&] { build("DistributeRandom", toml::table{{"steps", 0}}); }, {"'steps' must be positive"});
  test::expectBadInput([&] { build("FindIsoHillclimber", toml::table{{"step", 1}}); }, {"missing required key 'iso'"});
  // A swarm with no iso-value of its own needs one given.
  Swarm s;
  apply("InitRandomPositions", toml::table{{"count", 10}}, vol, s);
  test::expectBadInput([&] { apply("DistributeFloaters", toml::table{{"steps", 1}}, vol, s); }, {"no iso-value"});
}

TEST(Redistribution, EvensOutTheBonsai) {
  VF_REQUIRE_SHARED(path, "bonsai.vti");
  Volume vol(loadVoxelData(path));
  Swarm s = located(vol, 0.01, "50");
  SwarmQuality before = measureSwarm(s, vol, s.isoNormalised, 2);
  apply("DistributeFloaters", toml::table{{"steps", 25}}, vol, s);
  SwarmQuality after = measureSwarm(s, vol, s.isoNormalised, 2);
  EXPECT_GT(before.nnCv, 0.5);
  EXPECT_LT(after.nnCv, 0.15);
  EXPECT_LT(after.surfaceErrorMean, 0.1);
}
