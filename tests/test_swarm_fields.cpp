// The swarm's optional per-fly fields: empty until filled, then kept the
// size of the swarm by add, compact and clear; a missing field names the
// behaviour that fills it.
#include <gtest/gtest.h>

#include "particles/swarm.h"
#include "test_support.h"

using namespace vf;

namespace {
Swarm threeFlies() {
  Swarm s;
  s.name = "bone";
  for (int i = 0; i < 3; ++i) s.add(Vec3f(float(i), 0, 0), Vec3f(0, 0, 1), 0.5f);
  return s;
}
}  // namespace

TEST(SwarmFields, EmptyUntilFilledThenFollowTheFlies) {
  Swarm s = threeFlies();
  EXPECT_TRUE(s.filledFields().empty());
  s.fill(s.kappa1, 2.0f);
  s.fill(s.d1, Vec3f(1, 0, 0));
  s.fill(s.link, LinkPair{0, 1});
  EXPECT_EQ(s.filledFields(), (std::vector<std::string>{"kappa1", "d1", "link"}));
  s.add(Vec3f(9, 0, 0), Vec3f(0, 0, 1), 0.1f);
  ASSERT_EQ(s.kappa1.values.size(), 4u);
  EXPECT_FLOAT_EQ(s.kappa1[3], 0.0f) << "a fly added later starts at the field's default";
  EXPECT_EQ(s.link[3], (LinkPair{-1, -1}));
  EXPECT_TRUE(s.kappa2.values.empty()) << "unfilled fields stay empty";
  s.kappa1[2] = 7.0f;
  s.compact({1, 0, 1, 1});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.kappa1.values, (std::vector<float>{2.0f, 7.0f, 0.0f}));
  EXPECT_EQ(s.d1.values.size(), 3u);
  EXPECT_TRUE(s.link.values.empty()) << "links index flies: compacting drops them";
  s.reserve(100);
  s.clear();
  EXPECT_TRUE(s.filledFields().empty());
}

TEST(SwarmFields, CopiesCarryTheirFields) {
  Swarm s = threeFlies();
  s.fill(s.rho, 0.25f);
  Swarm copy = s;
  copy.rho[0] = 1.0f;
  EXPECT_FLOAT_EQ(s.rho[0], 0.25f);
  EXPECT_EQ(copy.filledFields(), (std::vector<std::string>{"rho"}));
}

TEST(SwarmFields, AMissingFieldNamesTheBehaviourThatFillsIt) {
  Swarm s = threeFlies();
  test::expectBadInput([&] { s.require("k1", "SmoothField"); }, {"swarm \"bone\"", "SmoothField needs k1", "Curvature"});
  s.fill(s.k1, Vec3f(1, 0, 0));
  EXPECT_NO_THROW(s.require("k1", "SmoothField"));
  s.add(Vec3f(0), Vec3f(0, 0, 1), 0.f);
  EXPECT_NO_THROW(s.require("k1", "SmoothField"));
}

TEST(SwarmFields, AFieldFilledOnAnEmptySwarmCountsAsFilled) {
  Swarm s;
  s.name = "none";
  s.fill(s.k1, Vec3f(1, 0, 0));
  EXPECT_NO_THROW(s.require("k1", "SmoothField")) << "the behaviour that fills it ran";
  s.add(Vec3f(0), Vec3f(0, 0, 1), 0.5f);
  EXPECT_EQ(s.k1.values.size(), 1u);
}
