// InitIsoBruteforce on shapes with known surfaces: every fly lies on the
// surface, normals point outwards, counts scale with 1/Δx², and the output is
// the same for any thread count.
#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "test_support.h"
#include "volume/phantom.h"
#include "volume/volume.h"

using namespace vf;

namespace {
Swarm locate(const Volume& vol, const std::string& iso, double step, int threads, uint64_t seed = 1) {
  toml::table t{{"iso", iso}, {"step", step}};
  Params p(&t, "test", "bruteforce");
  auto b = makeBehaviour("InitIsoBruteforce", p);
  Session session;
  b->prepare(vol, session.limits());
  Swarm s;
  RunContext ctx{session, vol};
  ctx.threads = threads;
  ctx.seed = seed;
  b->init(s, ctx);
  while (!b->done()) b->step(s, ctx);
  return s;
}
}  // namespace

TEST(InitIsoBruteforce, FliesLieOnTheSphere) {
  const int size = 64;
  Volume vol(makePhantom(PhantomShape::Sphere, size));
  AnalyticShape shape = analyticShape(PhantomShape::Sphere, size);
  Swarm s = locate(vol, "127.5", 0.02, 2);
  ASSERT_GT(s.size(), 1000u);
  double worst = 0, voxel = vol.voxelInWindow()[0];
  for (size_t i = 0; i < s.size(); ++i) {
    Vec3d p(s.position[i]);
    worst = std::max(worst, std::abs(analyticSignedDistance(PhantomShape::Sphere, shape, p)));
    Vec3d radial = p - shape.centre;
    radial.normalize();
    EXPECT_GT(Vec3d(s.normal[i]).dot(radial), 0.99);
  }
  EXPECT_LT(worst / voxel, 0.1) << "worst distance to the analytic sphere in voxels";
  // Area 4πR² sampled with ~ three edges crossed per lattice cell face: the
  // count grows as 1/Δx².
  Swarm fine = locate(vol, "127.5", 0.01, 2);
  EXPECT_NEAR(double(fine.size()) / double(s.size()), 4.0, 0.3);
}

TEST(InitIsoBruteforce, IndependentOfThreadCount) {
  Volume vol(makePhantom(PhantomShape::Torus, 48));
  Swarm a = locate(vol, "50%", 0.015, 1), b = locate(vol, "50%", 0.015, 2), c = locate(vol, "50%", 0.015, 7);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.position[i], b.position[i]);
    EXPECT_EQ(a.position[i], c.position[i]);
    EXPECT_EQ(a.random[i], c.random[i]);
  }
  Swarm d = locate(vol, "50%", 0.015, 2, 99);
  EXPECT_NE(a.random[0], d.random[0]) << "the seed changes the per-fly random values";
}

TEST(InitIsoBruteforce, RejectsBadParameters) {
  Volume vol(makePhantom(PhantomShape::Sphere, 16));
  auto build = [&](toml::table t) {
    Params p(&t, "scene.toml", "swarm \"s\" script step 1");
    makeBehaviour("InitIsoBruteforce", p)->prepare(vol, ResourceLimits{});
  };
  test::expectBadInput([&] { build(toml::table{{"step", 0.01}}); }, {"scene.toml", "missing required key 'iso'"});
  test::expectBadInput([&] { build(toml::table{{"iso", 100}, {"step", -0.01}}); }, {"'step' must be positive"});
  test::expectBadInput([&] { build(toml::table{{"iso", 900}}); }, {"outside the data range"});
  test::expectBadInput([&] { build(toml::table{{"iso", 100}, {"stpe", 0.01}}); },
                       {"unknown key 'stpe'", "known keys: iso, step, append"});
}
