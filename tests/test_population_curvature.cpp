// Curvature-dependent density (ControlPopulation.curvature_density, after
// Meyer et al. 2005): on two spheres of radii 0.09 and 0.27 the spacing each
// ends with follows h_i = h / (1 + α·h/R), and α = 0 (or no key) leaves the
// flies exactly as they were; the flies do not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <toml++/toml.h>

#include "behaviour_support.h"
#include "behaviours/behaviour.h"
#include "test_support.h"
#include "volume/volume.h"

using namespace vf;

namespace {

struct Ball {
  Vec3d centre;
  double radius;
};

// Two separate spheres (window units; the window is 1 × 0.6 × 0.6), bright
// inside, a tanh edge two voxels wide so the blurred curvature is clean.
const Ball kSmall{{0.15, 0.3, 0.3}, 0.09}, kLarge{{0.66, 0.3, 0.3}, 0.27};

const Volume& twoSpheres() {
  static const Volume v = [] {
    VoxelData d;
    d.dims = {160, 96, 96};
    d.type = ScalarType::Float32;
    d.formatRange = {0.0, 1.0};
    d.source = "two spheres";
    const double voxel = 1.0 / 159.0, width = 2.0 * voxel;
    d.values.resize(d.voxelCount());
    for (size_t z = 0; z < d.dims[2]; ++z)
      for (size_t y = 0; y < d.dims[1]; ++y)
        for (size_t x = 0; x < d.dims[0]; ++x) {
          const Vec3d p(double(x) * voxel, double(y) * voxel, double(z) * voxel);
          double f = 0;
          for (const Ball& b : {kSmall, kLarge})
            f = std::max(f, 0.5 + 0.5 * std::tanh((b.radius - (p - b.centre).length()) / width));
          d.values[(z * d.dims[1] + y) * d.dims[0] + x] = float(f);
        }
    return Volume(std::move(d));
  }();
  return v;
}

void apply(const std::string& type, toml::table t, const Volume& vol, Swarm& s, int threads = 2) {
  test::runBehaviour(type, std::move(t), vol, s, threads);
}

constexpr double kH = 0.02;

// Population control reaches its spacing from above, removing flies; where
// it must add most of them it settles up to a fifth sparse (a split needs a
// hole wider than 0.75 h_i), so each run starts from a lattice denser than
// its target: `step` 0.016 holds 1.4 times the flies of spacing 0.02, 0.0085
// 1.6 times those of 0.0094 on the small sphere.
Swarm controlled(const toml::table& extra, double step, int threads = 2) {
  Swarm s;
  apply("InitIsoBruteforce", toml::table{{"iso", 0.5}, {"step", step}}, twoSpheres(), s, threads);
  toml::table t{{"spacing", kH}, {"rounds", 40}, {"settle", 0.002}, {"backend", "reference"}};
  for (const auto& [k, v] : extra) t.insert(k, v);
  apply("ControlPopulation", t, twoSpheres(), s, threads);
  return s;
}

// The spacing of a hexagonal packing with the sphere's flies: area per fly
// = √3/2·h².
double spacingOn(const Swarm& s, const Ball& b) {
  size_t n = 0;
  for (const Vec3f& p : s.position)
    if ((Vec3d(p) - b.centre).length() < b.radius + 0.05) ++n;
  const double area = 4.0 * M_PI * b.radius * b.radius;
  return n ? std::sqrt(2.0 * area / (std::sqrt(3.0) * double(n))) : 0.0;
}

double expected(double alpha, const Ball& b) { return std::max(kH / (1.0 + alpha * kH / b.radius), 0.25 * kH); }

}  // namespace

TEST(PopulationCurvature, SpacingFollowsTheRadiusOfCurvature) {
  const double alpha = 5.0;
  const Swarm s = controlled(toml::table{{"curvature_density", alpha}}, 0.0085);
  const Swarm off = controlled(toml::table{}, 0.016);
  const double small = spacingOn(s, kSmall), large = spacingOn(s, kLarge);
  const double small0 = spacingOn(off, kSmall), large0 = spacingOn(off, kLarge);
  std::printf("alpha %g: spacing %.5f (small) %.5f (large), %zu flies; alpha 0: %.5f %.5f, %zu flies\n", alpha, small,
              large, s.size(), small0, large0, off.size());
  // Off, both spheres settle at h. On, h_i = 0.0094 on the small sphere and
  // 0.0146 on the large one, a ratio of 1.54 (measured: 0.0097, 0.0148,
  // 1.52). The band of population control (density 0.9..1.1 of a hexagonal
  // packing's, about ±5% in spacing) and the blurred field's curvature
  // (within a few per cent of 1/R) allow 7% each and 5% on the ratio.
  EXPECT_NEAR(small0 / kH, 1.0, 0.05);
  EXPECT_NEAR(large0 / kH, 1.0, 0.05);
  EXPECT_NEAR(small / expected(alpha, kSmall), 1.0, 0.07) << small;
  EXPECT_NEAR(large / expected(alpha, kLarge), 1.0, 0.07) << large;
  const double ratio = large / small, want = expected(alpha, kLarge) / expected(alpha, kSmall);
  EXPECT_NEAR(ratio / want, 1.0, 0.05) << ratio << " vs " << want;
}

TEST(PopulationCurvature, ZeroLeavesTheFliesUnchanged) {
  const Swarm off = controlled(toml::table{}, 0.016);
  const Swarm zero = controlled(toml::table{{"curvature_density", 0.0}}, 0.016);
  ASSERT_EQ(off.size(), zero.size());
  EXPECT_EQ(std::memcmp(off.position.data(), zero.position.data(), off.size() * sizeof(Vec3f)), 0);
  EXPECT_EQ(std::memcmp(off.normal.data(), zero.normal.data(), off.size() * sizeof(Vec3f)), 0);
}

TEST(PopulationCurvature, SameFliesForAnyThreadCount) {
  const Swarm one = controlled(toml::table{{"curvature_density", 5.0}}, 0.016, 1);
  const Swarm two = controlled(toml::table{{"curvature_density", 5.0}}, 0.016, 2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.position.data(), two.position.data(), one.size() * sizeof(Vec3f)), 0);
}

TEST(PopulationCurvature, BadValuesAreRefused) {
  auto make = [](toml::table t) {
    Params p(&t, "s.toml", "ControlPopulation");
    makeBehaviour("ControlPopulation", p);
  };
  test::expectBadInput([&] { make(toml::table{{"curvature_density", -1.0}}); }, {"s.toml", "curvature_density"});
  test::expectBadInput([&] { make(toml::table{{"curvature_scale", 50.0}}); }, {"s.toml", "curvature_scale"});
}
