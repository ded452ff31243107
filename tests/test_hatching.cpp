// Hatching (thesis 5.3): traced hatches stay on the surface, are cut where
// their flies are hidden, shade by density with the two-threshold
// cross-hatching rule, and refuse a field nobody filled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "styles/even_spacing.h"
#include "styles/hatch_tracer.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

using Ran = test::RanScene;

Ran run(const std::string& text) { return test::runSceneText(text, 2, Backend::Reference, "hatch.toml"); }

std::string sphereScene(const std::string& visualiser, bool filter = true) {
  return std::string("seed = 2\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 20\nelevation = 10\n"
                     "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
                     "[[swarm]]\nname = \"ball\"\nfilter = ") +
         (filter ? "true" : "false") +
         "\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\nstep = 0.02\n"
         "[swarm.visualiser]\n" + visualiser + "\n";
}

size_t strokes(const Drawing& d, size_t layer = 0) {
  size_t n = 0;
  for (const auto& m : d.marks.marks) n += m.layer == layer && m.kind == Mark::Kind::Stroke;
  return n;
}

Drawing render(const Ran& r) {
  const View view = sceneViews(r.scene, r.volumes).front();
  return renderView(*r.session, r.scene, r.volumes, view, 2);
}

// The sphere hatched along the superior direction.
Ran superiorSphere() { return run(sphereScene("type = \"Hatch\"\ndirection = [0, 0, 1]")); }

// Calls check(i) for every 11th fly off the poles (|n.z| <= 0.8), where
// the superior direction has a tangent; returns how many it checked.
template <class Check>
size_t forFliesOffThePoles(const Swarm& s, Check check) {
  size_t checked = 0;
  for (size_t i = 0; i < s.size(); i += 11) {
    if (std::abs(Vec3d(s.normal[i]).z()) > 0.8) continue;
    check(i);
    ++checked;
  }
  return checked;
}

// A tracer of hatches of `length` segments along the superior direction
// for r's flies (r must outlive it).
HatchTracer superiorTracer(const Ran& r, double length) {
  const Swarm& s = r.scene.swarms[0].swarm;
  HatchSettings hs;
  hs.preferred = Vec3d(0, 0, 1);
  hs.length = length;
  return HatchTracer(s, r.volume(), s.isoNormalised, hs, 0.02, 2);
}

}  // namespace

TEST(Hatching, TracedHatchesStayOnTheSurface) {
  const Ran r = superiorSphere();
  const Swarm& s = r.scene.swarms[0].swarm;
  double worst[2] = {0, 0};
  for (int reproject = 0; reproject < 2; ++reproject) {
    HatchSettings hs;
    hs.preferred = Vec3d(0, 0, 1);
    hs.segments = 10;
    hs.length = 0.01;
    hs.reproject = reproject == 1;
    const HatchTracer t(s, r.volume(), s.isoNormalised, hs, 0.02, 2);
    for (size_t i = 0; i < s.size(); i += 7)
      for (const auto& p : t.trace(i, false).points) worst[reproject] = std::max(worst[reproject], t.surfaceDistanceVoxels(p));
  }
  std::printf("hatch points off the sphere (max |F - iso| / |grad F|): %.3f voxels without reprojection, %.3f with\n",
              worst[0], worst[1]);
  EXPECT_LT(worst[1], 0.1) << "reprojected hatches lie on the surface";
  EXPECT_LT(worst[1], worst[0]) << "reprojection helps";
  EXPECT_LT(worst[0], 2.0) << "even unprojected, 10 segments of 0.01 stay near a sphere of radius 0.35";
}

TEST(Hatching, HatchesFollowThePreferredDirectionInTheTangentPlane) {
  const Ran r = superiorSphere();
  const Swarm& s = r.scene.swarms[0].swarm;
  const HatchTracer t = superiorTracer(r, 0.005);
  const size_t checked = forFliesOffThePoles(s, [&](size_t i) {
    const Vec3d n(s.normal[i]);
    const auto h = t.trace(i, false);
    ASSERT_GE(h.points.size(), 2u);
    Vec3d seg = h.points[h.points.size() / 2] - h.points[h.points.size() / 2 - 1];
    seg.normalize();
    // Along the meridian: perpendicular to the normal, in the plane of z and n.
    EXPECT_NEAR(seg.dot(n), 0.0, 0.15);
    EXPECT_NEAR(std::abs(seg.dot(Vec3d(0, 0, 1).cross(n).unit())), 0.0, 0.15);
  });
  EXPECT_GT(checked, 50u);
}

TEST(Hatching, TheCrossHatchOfAPreferredDirectionRunsAcrossIt) {
  // Found by looking at figure 5.13's recreation: the second hatch once
  // followed the first direction after its first step.
  const Ran r = superiorSphere();
  const Swarm& s = r.scene.swarms[0].swarm;
  const HatchTracer t = superiorTracer(r, 0.005);
  const size_t checked = forFliesOffThePoles(s, [&](size_t i) {
    const auto a = t.trace(i, false), b = t.trace(i, true);
    ASSERT_EQ(b.points.size(), 11u) << "the cross hatch is traced in full";
    for (size_t k = 0; k + 1 < b.points.size(); ++k) {
      Vec3d sb = b.points[k + 1] - b.points[k];
      sb.normalize();
      EXPECT_LT(std::abs(sb.z()), 0.2) << "a latitude line, across the superior direction, at segment " << k;
    }
  });
  EXPECT_GT(checked, 50u);
}

TEST(Hatching, SegmentVisibilityCutsHatchesWhereTheirFliesAreHidden) {
  // The head phantom: the skull's hatches vanish behind the skin when both
  // filter, and come through when the skin does not.
  auto scene = [](bool skinFilters) {
    test::HeadScene h;
    h.files = R"(["h.svg"])";
    h.swarms = {{"skin", "40", "", skinFilters ? "true" : "false", 8, "type = \"Hide\"\n"},
                {"bone", "200", "", "true", 0, "type = \"Hatch\"\ndirection = [0, 0, 1]\nlength = 0.004\n"}};
    return test::headSceneText(h);
  };
  const Drawing hidden = render(run(scene(true))), seen = render(run(scene(false)));
  EXPECT_GT(strokes(seen, 1), 300u);
  EXPECT_LT(strokes(hidden, 1), strokes(seen, 1) / 20) << "segments whose fly is hidden are not drawn";
}

TEST(Hatching, DensityKeepsTheExpectedFractionAndCrossHatchesTheDark) {
  // One short segment per hatch, so one stroke per drawn hatch.
  const std::string base = "type = \"HatchDensity\"\ndirection = [0, 0, 1]\nsegments = 1\nlength = 0.002\n";
  Ran all = run(sphereScene("type = \"Hatch\"\ndirection = [0, 0, 1]\nsegments = 1\nlength = 0.002\n"));
  const View view = sceneViews(all.scene, all.volumes).front();
  const ViewVisibility seen = sceneVisibility(*all.session, all.scene, all.volumes, view, 2);
  double expected = 0;
  const Swarm& s = all.scene.swarms[0].swarm;
  for (size_t i = 0; i < s.size(); ++i)
    if (seen.labels[0][i] == 1)
      expected += 1.0 - view.light.diffuse(Vec3d(s.normal[i]), Vec3d(s.position[i]), view.camera);
  const size_t single = strokes(render(run(sphereScene(base + "power = 1.0\n"))));
  EXPECT_NEAR(double(single) / expected, 1.0, 0.12) << single << " hatches for " << expected << " expected";
  const size_t crossAll = strokes(render(run(sphereScene(base + "cross = true\nthreshold2 = 1.0\n"))));
  const size_t crossNone = strokes(render(run(sphereScene(base + "cross = true\nthreshold2 = 0.0\n"))));
  EXPECT_NEAR(double(crossAll), 2.0 * double(single), 0.1 * double(single)) << "every drawn fly lit below threshold2 gets both";
  EXPECT_NEAR(double(crossNone), double(single), 0.05 * double(single)) << "none does at threshold2 = 0";
}

TEST(Hatching, RendersAreIdenticalRunToRun) {
  const std::string text = sphereScene("type = \"HatchDensity\"\ndirection = [1, 0, 1]\ncross = true");
  const Drawing a = render(run(text)), b = render(run(text));
  ASSERT_EQ(a.marks.points.size(), b.marks.points.size());
  EXPECT_TRUE(a.marks.points == b.marks.points);
}

TEST(Hatching, AFieldNobodyFilledIsRefusedBeforeAnyWork) {
  // Refused when the scene is read, before the volume loads or any fly is made.
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = \"field\""), "h.toml", ""); },
                       {"h.toml:14", "ball", "visualiser (Hatch)", "d1", "SmoothField"});
  // A step's own needs name the step's line: SmoothField with no Curvature before it.
  const std::string noCurvature = "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"x.svg\"]\n"
                                  "[[swarm]]\nname = \"ball\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n"
                                  "[[swarm.script]]\ntype = \"SmoothField\"\n[swarm.visualiser]\ntype = \"Dots\"\n";
  test::expectBadInput([&] { parseSceneText(noCurvature, "s.toml", ""); },
                       {"s.toml:13", "script step 2 (SmoothField)", "needs k1, which Curvature fills"});
  // Links a ControlPopulation step dropped must be made again.
  const std::string dropped = test::replaceOnce(noCurvature, "type = \"SmoothField\"\n",
                                                "type = \"LinkHatches\"\ndirection = [0, 0, 1]\n[[swarm.script]]\ntype = \"ControlPopulation\"\n"
                                                "[[swarm.script]]\ntype = \"DistributeLinks\"\ndirection = [0, 0, 1]\n");
  test::expectBadInput([&] { parseSceneText(dropped, "s.toml", ""); }, {"DistributeLinks needs link", "link again"});
}

TEST(Hatching, BadParametersNameFileAndLine) {
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = \"sideways\""), "h.toml", ""); },
                       {"h.toml:", "direction"});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = [0, 0, 0]"), "h.toml", ""); },
                       {"h.toml:", "non-zero"});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = [0, 1]"), "h.toml", ""); },
                       {"h.toml:", "3 numbers"});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\nsegments = 0"), "h.toml", ""); },
                       {"h.toml:", "segments"});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"HatchDensity\"\nthreshold2 = 2"), "h.toml", ""); },
                       {"h.toml:", "threshold2"});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = [0, 0, 1]\nfallback = [1, 0, 0]"), "h.toml", ""); },
                       {"h.toml:", "'fallback' only applies to direction = \"field\""});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\ndirection = [0, 0, 1]\nfallback = \"up\""), "h.toml", ""); },
                       {"h.toml:", "\"view_up\""});
  test::expectBadInput([] { parseSceneText(sphereScene("type = \"Hatch\"\nmax_turn = -5"), "h.toml", ""); },
                       {"h.toml:", "max_turn"});
}

TEST(Hatching, EvenSpacingMakesTheGapsBetweenHatchesMoreUniform) {
  const Ran r = superiorSphere();
  const Swarm& s = r.scene.swarms[0].swarm;
  const HatchTracer t = superiorTracer(r, 0.01);
  std::vector<HatchTracer::Hatch> plain, spaced;
  std::vector<size_t> order(s.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s.random[a] < s.random[b]; });
  EvenSpacing even(0.04);
  for (size_t i : order) {
    if (std::abs(Vec3d(s.normal[i]).z()) > 0.9) continue;
    auto h = t.trace(i, false);
    plain.push_back(h);
    if (even.accept(h)) spaced.push_back(h);
  }
  // As many plain hatches as the spaced set keeps, picked at random: what
  // density thinning gives at the same tone.
  const std::vector<HatchTracer::Hatch> thinned(plain.begin(), plain.begin() + long(spaced.size()));
  const auto a = hatchSeparation(plain, 0.15), b = hatchSeparation(spaced, 0.15), c = hatchSeparation(thinned, 0.15);
  std::printf("sphere, hatches of 10 x 0.01, gap from a hatch's fly to the nearest other hatch: plain tracing %zu "
              "hatches mean %.4f CV %.3f; %zu random ones mean %.4f CV %.3f; evenly spaced (0.04) %zu hatches mean "
              "%.4f CV %.3f\n",
              plain.size(), a[0], a[1], thinned.size(), c[0], c[1], spaced.size(), b[0], b[1]);
  EXPECT_LT(b[1], c[1]) << "more uniform than the same number of hatches picked at random";
  ASSERT_GT(spaced.size(), 50u);
  EXPECT_LT(spaced.size(), plain.size() / 2);
  EXPECT_GT(b[0], 0.5 * 0.04) << "no hatch starts within half the spacing of another";
  EXPECT_LT(b[1], a[1]) << "gaps between hatches are more uniform";
}
