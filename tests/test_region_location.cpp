// Location only where the region is: a swarm with a region or a clip walks
// the brute-force lattice only in its domain's box, and its flies, their
// random values and the pictures are the bytes a walk of the whole window
// gives. The whole-window walk to compare with is the one the runner did
// before: the same prepared behaviour run by RunOptions::resume with no
// RunContext::within or domain, keeping the flies inside after each step,
// then the rest of the script by the runner as usual.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include <toml++/toml.h>

#include "anatomy_support.h"
#include "scene/runner.h"
#include "scene/scene_volumes.h"
#include "scene/swarm_domains.h"
#include "test_support.h"
#include "volume/label_distance.h"

namespace vf {
namespace {

struct Ran {
  std::unique_ptr<Session> session;
  Scene scene;
  SceneVolumes volumes;
  std::vector<std::string> files;
};

// Runs `text` and writes its outputs into `out`. `wholeWindow`: locate
// every swarm (its first script step) over the whole window.
Ran run(const std::string& text, const std::string& out, bool wholeWindow, const ResourceLimits& limits = {}) {
  Ran r{std::make_unique<Session>(limits), parseSceneText(text, "region.toml", ""), {}, {}};
  r.volumes = loadSceneVolumes(*r.session, r.scene, 2);
  RunOptions opt;
  opt.threads = 2;
  opt.backend = Backend::Reference;
  opt.outDir = out;
  if (wholeWindow)
    opt.resume = [&](size_t i, SwarmSpec& spec) -> size_t {
      RunContext ctx{*r.session, r.volumes.of(spec)};
      ctx.seed = r.scene.seed;
      ctx.threads = 2;
      ctx.swarmIndex = i;
      ctx.pageMmPerUnit = pageMmPerUnit(r.scene, r.volumes);
      Behaviour& b = *spec.script.at(0).behaviour;
      b.init(spec.swarm, ctx);
      if (spec.domain) keepInside(spec.swarm, *spec.domain);
      while (!b.done()) {
        b.step(spec.swarm, ctx);
        if (spec.domain) keepInside(spec.swarm, *spec.domain);
      }
      return 1;
    };
  runScripts(*r.session, r.scene, r.volumes, opt);
  const View view = sceneViews(r.scene, r.volumes).front();
  const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  r.files = writeOutputs(*r.session, r.scene, d, opt);
  return r;
}

template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The walked and whole lattice points a location step's report names.
std::pair<double, double> walkedPoints(const SwarmSpec& spec) {
  const std::string r = spec.script.at(0).behaviour->report();
  const auto at = r.find("; walked ");
  if (at == std::string::npos) return {-1, -1};
  double walked = 0, whole = 0;
  std::sscanf(r.c_str() + at, "; walked %lf of %lf", &walked, &whole);
  return {walked, whole};
}

// Runs `text` both ways and expects the same flies and the same files.
void expectSameAsWholeWindow(const std::string& text, const std::string& dir, size_t minFlies = 200) {
  const Ran boxed = run(text, dir + "/boxed", false), whole = run(text, dir + "/whole", true);
  ASSERT_EQ(boxed.scene.swarms.size(), whole.scene.swarms.size());
  for (size_t i = 0; i < boxed.scene.swarms.size(); ++i) {
    const SwarmSpec &a = boxed.scene.swarms[i], &b = whole.scene.swarms[i];
    EXPECT_GE(a.swarm.size(), minFlies) << a.style.name;
    EXPECT_EQ(a.swarm.size(), b.swarm.size()) << a.style.name;
    EXPECT_TRUE(sameBytes(a.swarm.position, b.swarm.position)) << a.style.name << ": positions";
    EXPECT_TRUE(sameBytes(a.swarm.normal, b.swarm.normal)) << a.style.name << ": normals";
    EXPECT_TRUE(sameBytes(a.swarm.random, b.swarm.random)) << a.style.name << ": random values";
    const auto [walked, points] = walkedPoints(a);
    ASSERT_TRUE(a.within) << a.style.name << ": a region or clip gives a box";
    EXPECT_GT(walked, 0) << a.style.name << ": " << a.script[0].behaviour->report();
    EXPECT_LT(walked, points) << a.style.name;
    std::printf("%-8s %6zu flies, walked %.1f%% of the lattice\n", a.style.name.c_str(), a.swarm.size(),
                100.0 * walked / points);
  }
  ASSERT_EQ(boxed.files.size(), whole.files.size());
  for (size_t f = 0; f < boxed.files.size(); ++f) {
    const std::string sa = test::readText(boxed.files[f]), sb = test::readText(whole.files[f]);
    EXPECT_GT(sa.size(), 1000u) << boxed.files[f];
    EXPECT_TRUE(sa == sb) << boxed.files[f] << " differs from " << whole.files[f];
  }
}

std::string swarm(const std::string& name, const std::string& volume, const std::string& iso,
                  const std::string& region, const std::string& locate = "", bool filter = true) {
  return "[[swarm]]\nname = \"" + name + "\"\nvolume = \"" + volume + "\"\nfilter = " + (filter ? "true" : "false") +
         "\n" + region +
         "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + iso + "\nstep = 0.012\n" + locate +
         "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 3\nbackend = \"reference\"\n"
         "[swarm.visualiser]\ntype = \"Dots\"\n";
}

const char* kView = "[camera]\nazimuth = 30\nelevation = 20\n[output]\nfiles = [\"r.svg\"]\nwidth_mm = 60\n"
                    "height_mm = 60\ndpi = 100\n";

TEST(RegionLocation, BoxSphereLabelsAndClipsLocateTheSameFlies) {
  // The 64³ head (1 mm voxels) and its tissue labels on the same grid.
  std::string text = std::string("seed = 5\n[[volume]]\nname = \"ct\"\nphantom = \"head\"\nsize = 64\n") +
                     "[[volume]]\nname = \"seg\"\nkind = \"labels\"\nphantom = \"head-labels\"\nsize = 64\n" + kView +
                     "[[clip]]\npoint = [30, 32, 36]\nnormal = [0.8, 0, 0.6]\nswarms = [\"cut\"]\n" +
                     "[[clip]]\npoint = [30, 30, 20]\nnormals = [[0, -1, 0], [0, 0, 1]]\nswarms = [\"boxcut\"]\n" +
                     swarm("box", "ct", "200", "[swarm.region]\nbox = [[8, 10, 20], [40, 44, 58]]\n") +
                     // The largest jitter reaches farthest from its edge.
                     swarm("ball", "ct", "40",
                           "[swarm.region]\nsphere = { centre = [32, 14, 40], radius_mm = 12 }\nmargin_mm = 2\n",
                           "jitter = 4\n") +
                     swarm("brain", "ct", "100", "[swarm.region]\nvolume = \"seg\"\nlabels = [\"brain\"]\nmargin_mm = 1.5\n") +
                     swarm("cut", "ct", "40", "") +
                     swarm("boxcut", "ct", "200", "[swarm.region]\nbox = [[4, 4, 4], [60, 50, 40]]\n");
  expectSameAsWholeWindow(text, test::scratchDir());
}

TEST(RegionLocation, ObliqueGridsLocateTheSameFlies) {
  // A scan on a tilted, anisotropic grid and a label map on another one:
  // every box goes through both frames.
  const std::string dir = test::scratchDir();
  const Vec3d c(10.0, -4.0, 22.0);
  const test::TestGrid scan = test::TestGrid::centredOn(c, {40, 36, 30}, Vec3d(1.0, 1.1, 1.4), test::rotation(25, 15));
  const test::TestGrid labels = test::TestGrid::centredOn(c + Vec3d(1, 0, -1), {30, 30, 30}, Vec3d(1.2),
                                                          test::rotation(-10, 30));
  test::writeNrrd(dir + "/scan.nhdr", scan, "float", [&](const Vec3d& p) { return test::sphereField(p, c, 13.0); });
  test::writeNrrd(dir + "/seg.nhdr", labels, "uint8", [&](const Vec3d& p) {
    return (p - (c + Vec3d(8, 3, 2))).length() < 7.0 ? 1.0 : 0.0;
  });
  const std::string text = "seed = 2\n[[volume]]\nname = \"ct\"\nfile = \"" + dir + "/scan.nhdr\"\n" +
                           "[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + dir + "/seg.nhdr\"\n" + kView +
                           "[[clip]]\npoint = [11.8, -8.8, 25]\nnormal = [-0.3, 0.8, -0.5]\nswarms = [\"cut\"]\n" +
                           swarm("box", "ct", "127.5", "[swarm.region]\nbox = [[0, -12, 14], [14, 2, 40]]\n") +
                           swarm("ball", "ct", "127.5", "[swarm.region]\nsphere = { centre = [20, -4, 22], radius_mm = 8 }\n") +
                           swarm("label", "ct", "127.5", "[swarm.region]\nvolume = \"seg\"\nlabels = [1]\nmargin_mm = 1\n") +
                           swarm("cut", "ct", "127.5", "", "", false);
  expectSameAsWholeWindow(text, dir, 100);
}

TEST(RegionLocation, WalkFollowsTheRegionsShare) {
  // A box an eighth of the sphere phantom: the walk is that box and its
  // margin, not the volume.
  const std::string text = std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 64\n") + kView +
                           swarm("part", "main", "127.5", "[swarm.region]\nbox = [[0, 0, 0], [31.5, 31.5, 31.5]]\n");
  const Ran r = run(text, test::scratchDir(), false);
  const SwarmSpec& s = r.scene.swarms[0];
  ASSERT_TRUE(s.within);
  const Vec3d ext = r.volumes.frame().windowExtent();
  const double share = s.within->volume() / (ext[0] * ext[1] * ext[2]);
  EXPECT_NEAR(share, 0.125, 0.01);
  const auto [walked, points] = walkedPoints(s);
  // Grown by the reach of a jitter of 1 (4 steps of 0.012) on the inner sides.
  const double grown = std::pow(0.5 + 4 * 0.012 + 0.012, 3);
  EXPECT_GT(walked / points, share * 0.95);
  EXPECT_LT(walked / points, grown);
  std::printf("region share %.3f, walked %.3f of the lattice (the box grown by the jitter's reach: %.3f)\n", share,
              walked / points, grown);
  // A region outside the data walks nothing and makes no flies.
  const std::string nowhere = std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 32\n") + kView +
                              swarm("none", "main", "127.5",
                                    "allow_empty = true\n[swarm.region]\nbox = [[100, 100, 100], [120, 120, 120]]\n");
  const Ran e = run(nowhere, test::scratchDir(), false);
  EXPECT_EQ(e.scene.swarms[0].swarm.size(), 0u);
  EXPECT_EQ(walkedPoints(e.scene.swarms[0]).first, 0.0);
}

TEST(RegionLocation, LimitsFollowTheRegion) {
  // Too many flies for the whole sphere, few enough for an eighth of it:
  // the estimate before the walk counts the region's box alone.
  const std::string head = std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 64\n") + kView;
  const std::string locate = "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.004\n"
                             "[swarm.visualiser]\ntype = \"Dots\"\n";
  const std::string whole = head + "[[swarm]]\nname = \"all\"\n" + locate;
  const std::string part = head + "[[swarm]]\nname = \"part\"\n[swarm.region]\nbox = [[0, 0, 0], [31.5, 31.5, 31.5]]\n" + locate;
  ResourceLimits limits;
  limits.maxParticles = 60000;  // the whole surface: ~140k flies; the box: ~18k
  test::expectBadInput([&] { run(whole, test::scratchDir(), false, limits); }, {"'step' 0.004", "max-particles"});
  const Ran r = run(part, test::scratchDir(), false, limits);
  EXPECT_GT(r.scene.swarms[0].swarm.size(), 1000u);
}

TEST(RegionLocation, DomainBoundsHoldEveryPointInside) {
  // Random points of an oblique frame: each one a part contains lies in
  // its bounds, and the bounds are not much larger than what is inside.
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(5, 6, 7), {30, 40, 20}, Vec3d(1.0, 0.8, 1.5),
                                                     test::rotation(30, 20));
  const std::string dir = test::scratchDir();
  test::writeNrrd(dir + "/g.nhdr", g, "float", [](const Vec3d&) { return 1.0; });
  test::writeNrrd(dir + "/seg.nhdr", g, "uint8", [](const Vec3d& p) { return (p - Vec3d(8, 4, 9)).length() < 5 ? 1.0 : 0.0; });
  LoadOptions lo;
  const Volume frame(loadVoxelData(dir + "/g.nhdr", lo));
  const VoxelData seg = loadVoxelData(dir + "/seg.nhdr", lo);
  const ResourceLimits limits = ResourceLimits{}.resolved();
  auto dist = std::make_shared<LabelDistance>(seg, std::vector<int64_t>{1}, 2.0, limits, "seg");
  struct Case {
    const char* name;
    std::shared_ptr<const FlyDomain::Part> part;
  };
  const std::vector<Case> cases = {
      {"box", boxPart(Vec3d(0, 2, 4), Vec3d(8, 9, 10), 1.0, true)},
      {"sphere", spherePart(Vec3d(3, 8, 6), 4.0, 1.0, true)},
      {"labels", labelPart(dist, 2.0, true)},
      {"clip", clipPart(Vec3d(5, 6, 7), {Vec3d(0.6, 0.0, 0.8)})},
      {"wedge", clipPart(Vec3d(5, 6, 7), {Vec3d(1, 0, 0), Vec3d(0, 0, 1)})},
  };
  const Vec3d ext = frame.windowExtent();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Case& c : cases) {
    FlyDomain d(frame);
    d.add(c.part);
    const WindowBox b = d.windowBounds(ext);
    ASSERT_FALSE(b.empty()) << c.name;
    WindowBox seen{Vec3d(1e9), Vec3d(-1e9)};
    size_t inside = 0;
    for (int n = 0; n < 200000; ++n) {
      const Vec3d w(u(rng) * ext[0], u(rng) * ext[1], u(rng) * ext[2]);
      if (!d.contains(w)) continue;
      ++inside;
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(w[a], b.lo[a]) << c.name;
        ASSERT_LE(w[a], b.hi[a]) << c.name;
        seen.lo[a] = std::min(seen.lo[a], w[a]);
        seen.hi[a] = std::max(seen.hi[a], w[a]);
      }
    }
    ASSERT_GT(inside, 100u) << c.name;
    // A ball the domain excludes holds no point inside; most balls far
    // from the part are excluded.
    const double r = 0.03;
    size_t excluded = 0, far = 0;
    for (int n = 0; n < 20000; ++n) {
      const Vec3d w(u(rng) * ext[0], u(rng) * ext[1], u(rng) * ext[2]);
      const bool ex = d.excludesBall(w, r);
      excluded += ex;
      bool nearInside = false;
      for (int m = 0; m < 40; ++m) {
        Vec3d o(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        o *= r * std::cbrt(u(rng)) / std::max(o.length(), 1e-9);
        if (d.contains(w + o)) nearInside = true;
        if (ex) ASSERT_FALSE(d.contains(w + o)) << c.name;
      }
      far += !nearInside && !d.contains(w);
    }
    EXPECT_GT(double(excluded), 0.5 * double(far)) << c.name;
    // Tight: within two voxels of the points found inside on every side.
    const double slack = 2.0 * std::max({frame.voxelInWindow()[0], frame.voxelInWindow()[1], frame.voxelInWindow()[2]});
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(seen.lo[a] - b.lo[a], slack) << c.name << " axis " << a;
      EXPECT_LT(b.hi[a] - seen.hi[a], slack) << c.name << " axis " << a;
    }
  }
  // A complement bounds nothing; a clip and a region together, their overlap.
  FlyDomain outside(frame);
  outside.add(spherePart(Vec3d(3, 8, 6), 4.0, 0.0, false));
  EXPECT_TRUE(outside.windowBounds(ext).contains(WindowBox{Vec3d(0.0), ext}));
  FlyDomain both(frame);
  both.add(boxPart(Vec3d(0, 2, 4), Vec3d(8, 9, 10), 0.0, true));
  both.add(clipPart(Vec3d(5, 6, 7), {Vec3d(0.6, 0.0, 0.8)}));
  FlyDomain boxOnly(frame);
  boxOnly.add(boxPart(Vec3d(0, 2, 4), Vec3d(8, 9, 10), 0.0, true));
  EXPECT_TRUE(boxOnly.windowBounds(ext).contains(both.windowBounds(ext)));
  EXPECT_LT(both.windowBounds(ext).volume(), boxOnly.windowBounds(ext).volume());
}

}  // namespace
}  // namespace vf
