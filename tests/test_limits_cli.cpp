// Resource limits (core/limits.h) and bounded parameters (core/params.h):
// sizes parse, the limits refuse with the size needed and what would fit,
// InitIsoBruteforce's fly estimate is close to what it makes, and a count
// parameter outside its range fails at parse time naming the range.
#include <cmath>

#include "core/limits.h"
#include "core/session.h"
#include "core/params.h"
#include "styles/visualiser.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

std::string sphereScene(double step) {
  return "[volume]\nphantom = \"sphere\"\nsize = 48\n[output]\nfiles = [\"a.svg\"]\n[[swarm]]\nname = \"ball\"\n"
         "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = " + std::to_string(step) +
         "\n[swarm.visualiser]\ntype = \"Dots\"\n";
}

}  // namespace

TEST(ResourceLimits, ByteSizesParseInPowersOf1024) {
  EXPECT_EQ(parseByteSize("8G", "--max-memory"), uint64_t(8) << 30);
  EXPECT_EQ(parseByteSize("512M", "--max-memory"), uint64_t(512) << 20);
  EXPECT_EQ(parseByteSize("2GiB", "--max-memory"), uint64_t(2) << 30);
  EXPECT_EQ(parseByteSize("1.5 gb", "--max-memory"), uint64_t(1.5 * (1 << 30)));
  EXPECT_EQ(parseByteSize("4096", "--max-memory"), 4096u);
  for (const char* bad : {"", "lots", "-1G", "0", "8Q", "1e30T"})
    test::expectBadInput([&] { parseByteSize(bad, "--max-memory"); }, {"--max-memory", "not a memory size"});
  EXPECT_EQ(formatBytes(20.0 * 1024 * 1024), "20 MiB");
  EXPECT_EQ(formatBytes(1.5 * 1024 * 1024 * 1024), "1.5 GiB");
}

TEST(ResourceLimits, DefaultsAreHalfTheRamAndChecksNameTheOption) {
  const ResourceLimits d = Session().limits();
  EXPECT_EQ(d.maxMemory, physicalMemory() / 2);
  EXPECT_EQ(d.maxParticles, kDefaultMaxParticles);
  const ResourceLimits g{uint64_t(1) << 20, 1000};
  test::expectBadInput([&] { g.checkMemory("the thing", 3.0 * 1024 * 1024, "a smaller one would fit"); },
                       {"the thing would need 3.0 MiB", "--max-memory limit of 1.0 MiB", "a smaller one would fit"});
  test::expectBadInput([&] { g.checkParticles("swarm", 2.5e6, ""); }, {"about 2.5M flies", "--max-particles limit of 1000"});
  g.checkMemory("fits", 1000.0, "");
  g.checkParticles("fits", 1000.0, "");
}

TEST(ResourceLimits, BoundedParametersFailOutsideTheirRangeAndDocumentIt) {
  toml::table t{{"steps", int64_t(4294967295)}, {"rate", 7.5}};
  Params p(&t, "s.toml", "step 1 (X)");
  test::expectBadInput([&] { p.getInt("steps", 25, 1, 100000, "steps"); }, {"s.toml", "'steps' must be 1..100000, got 4294967295"});
  test::expectBadInput([&] { p.getDouble("rate", 0.5, 0.0, 1.0, "rate"); }, {"'rate' must be 0..1, got 7.5"});
  Params doc(nullptr, "", "X");
  EXPECT_EQ(doc.getInt("steps", 25, 1, 100000, "steps"), 25);
  ASSERT_EQ(doc.queried().size(), 1u);
  EXPECT_EQ(doc.queried()[0].range, "1..100000");
  // The count parameters carry their bound (DistributeFloaters and
  // ControlPopulation are bounded by their own owners, issue 10).
  const std::vector<std::pair<std::string, std::string>> counts = {
      {"DistributeRandom", "steps"},   {"DistributeLinks", "steps"},    {"InitRandomPositions", "count"},
      {"FindIsoHillclimber", "max_steps"}, {"SmoothField", "steps"},    {"SmoothField", "max_steps"},
      {"LinkHatches", "min_length"},   {"LinkHatches", "max_length"}};
  for (const auto& [name, key] : counts) {
    bool found = false;
    for (const auto& q : behaviourRegistry().parameters(name))
      if (q.key == key) {
        found = true;
        EXPECT_FALSE(q.range.empty()) << name << "." << key << " has no documented bound";
      }
    EXPECT_TRUE(found) << name << "." << key;
  }
  for (const auto& name : visualiserRegistry().names())
    for (const auto& q : visualiserRegistry().parameters(name))
      if (q.key == "segments" || q.key == "triangles") EXPECT_FALSE(q.range.empty()) << name << "." << q.key;
}

TEST(ResourceLimits, FlyEstimateIsCloseToWhatTheLocationMakes) {
  const size_t made = test::runSceneText(sphereScene(0.01)).scene.swarms[0].swarm.size();
  ASSERT_GT(made, 10000u);
  {
    // Half of what it makes: refused before anything is allocated.
    const ResourceLimits g{0, made / 2};
    test::expectBadInput([&] { test::runSceneText(sphereScene(0.01), 2, Backend::Reference, "test.toml", g); },
                         {"test.toml:11", "'step' 0.01", "--max-particles", "or larger would fit"});
  }
  {
    // A third more than it makes: runs.
    const ResourceLimits g{0, made + made / 3};
    EXPECT_EQ(test::runSceneText(sphereScene(0.01), 2, Backend::Reference, "test.toml", g).scene.swarms[0].swarm.size(),
              made);
  }
}

TEST(ResourceLimits, LocationInSlabsGivesTheSameFliesForAnyThreadCount) {
  const auto one = test::runSceneText(sphereScene(0.004), 1);
  const auto three = test::runSceneText(sphereScene(0.004), 3);
  const Swarm& a = one.scene.swarms[0].swarm;
  const Swarm& b = three.scene.swarms[0].swarm;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.random, b.random);
}
