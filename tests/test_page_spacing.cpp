// Spacing on the page (issue 12 §3, thesis future work 1): step_mm,
// spacing_mm and sigma_mm are lengths on the page at the scene's first view,
// converted with mm = window units · Camera::scale() · 25.4/72. With them the
// flies per page mm² of a sphere stay the same when the camera zooms (the
// stipple tone stays), while the window-unit forms put the same flies on a
// picture four times the area. Both forms at once, and a page form without
// a view, are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/phantom.h"

using namespace vf;

namespace {

// The sphere phantom's radius (lib/volume/phantom.h), window units.
constexpr double kSphereRadius = 0.35;

std::string sphereScene(double zoom, const std::string& script, const std::string& projection = "orthographic") {
  return "seed = 3\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 20\nelevation = 20\nzoom = " +
         std::to_string(zoom) + "\nprojection = \"" + projection +
         "\"\n[output]\nfiles = [\"a.svg\"]\nwidth_mm = 100\nheight_mm = 100\n[[swarm]]\nname = \"ball\"\n" + script +
         "[swarm.visualiser]\ntype = \"Dots\"\n";
}

double mmPerUnit(const test::RanScene& r) {
  return sceneViews(r.scene, r.volumes).front().camera.scale() * 25.4 / 72.0;
}

// Flies per page mm² of the sphere's outline (orthographic: a disc of the
// sphere's radius at the view's scale).
double fliesPerPageMm2(const test::RanScene& r) {
  const double radiusMm = kSphereRadius * mmPerUnit(r);
  return double(r.scene.swarms[0].swarm.size()) / (M_PI * radiusMm * radiusMm);
}

const char* kBruteforceMm = "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep_mm = 0.8\n";
const char* kBruteforceWindow = "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.0146\n";

}  // namespace

TEST(PageSpacing, StepMmIsTheViewsScale) {
  for (const char* projection : {"orthographic", "perspective"}) {
    auto r = test::runSceneText(sphereScene(1.3, kBruteforceMm, projection));
    // The runner's scale is the first view's at the look-at point.
    EXPECT_NEAR(r.scene.swarms[0].swarm.locationStep * mmPerUnit(r), 0.8, 1e-12) << projection;
  }
}

// The number after `key` in a behaviour's report ("σ=0.0123", "h=0.0091").
double reported(const test::RanScene& r, size_t step, const std::string& key) {
  const std::string text = r.scene.swarms[0].script[step].behaviour->report();
  const size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos) << text;
  return at == std::string::npos ? 0.0 : std::stod(text.substr(at + key.size()));
}

TEST(PageSpacing, SigmaMmAndSpacingMmAreTheViewsScale) {
  auto r = test::runSceneText(sphereScene(1.7, std::string(kBruteforceMm) +
                                                   "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsigma_mm = 1.5\n"
                                                   "steps = 1\n[[swarm.script]]\ntype = \"ControlPopulation\"\n"
                                                   "spacing_mm = 0.9\nrounds = 1\nsteps = 0\nfinal_steps = 0\n"));
  // Reports print six digits.
  EXPECT_NEAR(reported(r, 1, "σ=") * mmPerUnit(r) / 1.5, 1.0, 1e-5);
  EXPECT_NEAR(reported(r, 2, "h=") * mmPerUnit(r) / 0.9, 1.0, 1e-5);
}

TEST(PageSpacing, StepMmKeepsFliesPerPageAreaWhenZooming) {
  auto z1 = test::runSceneText(sphereScene(1.0, kBruteforceMm));
  auto z2 = test::runSceneText(sphereScene(2.0, kBruteforceMm));
  const double d1 = fliesPerPageMm2(z1), d2 = fliesPerPageMm2(z2);
  // About four times the flies on the same sphere...
  EXPECT_NEAR(double(z2.scene.swarms[0].swarm.size()) / double(z1.scene.swarms[0].swarm.size()), 4.0, 0.2);
  // ...so the tone stays: 1.5 crossings per Δx² (a lattice on a sphere)
  // over the disc of area π r², a sphere of area 4π r², makes 6/0.8² ≈ 9.4
  // flies per page mm² whatever the zoom. Measured: within 1% of each
  // other; the lattice's discretisation is well inside 3%.
  EXPECT_NEAR(d2 / d1, 1.0, 0.03) << d1 << " vs " << d2 << " flies/mm²";
  std::printf("step_mm 0.8: %zu and %zu flies, %.3f and %.3f flies per page mm²\n", z1.scene.swarms[0].swarm.size(),
              z2.scene.swarms[0].swarm.size(), d1, d2);
  EXPECT_NEAR(d1, 6.0 / (0.8 * 0.8), 0.05 * 6.0 / (0.8 * 0.8));

  // The window-unit step makes the same flies, on a picture four times the area.
  auto w1 = test::runSceneText(sphereScene(1.0, kBruteforceWindow));
  auto w2 = test::runSceneText(sphereScene(2.0, kBruteforceWindow));
  EXPECT_EQ(w1.scene.swarms[0].swarm.size(), w2.scene.swarms[0].swarm.size());
  EXPECT_NEAR(fliesPerPageMm2(w2) / fliesPerPageMm2(w1), 0.25, 1e-9);
}

TEST(PageSpacing, SpacingMmKeepsFliesPerPageAreaAfterPopulationControl) {
  const std::string script = std::string(kBruteforceMm).replace(std::string(kBruteforceMm).find("0.8"), 3, "1.2") +
                             "[[swarm.script]]\ntype = \"ControlPopulation\"\nspacing_mm = 1.0\nrounds = 6\n"
                             "final_steps = 10\nbackend = \"reference\"\n";
  auto z1 = test::runSceneText(sphereScene(1.0, script));
  auto z2 = test::runSceneText(sphereScene(2.0, script));
  const double d1 = fliesPerPageMm2(z1), d2 = fliesPerPageMm2(z2);
  // The two zooms agree to within 5%. A hexagonal packing of spacing h
  // holds 2/(√3 h²) flies per area: with h = 1 mm, 4·2/√3 ≈ 4.6 flies per
  // page mm² of the disc; population control settles about a fifth below it
  // (its add/remove band; docs/redistribution.md measures 0.82 on the
  // sphere), so 0.7..1 of it.
  EXPECT_NEAR(d2 / d1, 1.0, 0.05) << d1 << " vs " << d2 << " flies/mm²";
  std::printf("spacing_mm 1.0: %zu and %zu flies, %.3f and %.3f flies per page mm²\n",
              z1.scene.swarms[0].swarm.size(), z2.scene.swarms[0].swarm.size(), d1, d2);
  const double hex = 8.0 / std::sqrt(3.0);
  EXPECT_GT(d1, 0.7 * hex);
  EXPECT_LT(d1, 1.0 * hex);
}

TEST(PageSpacing, BothFormsAreRefused) {
  auto both = [](const std::string& type, const std::string& keys) {
    return sphereScene(1.0, std::string(kBruteforceWindow) + "[[swarm.script]]\ntype = \"" + type + "\"\n" + keys);
  };
  test::expectBadInput([] { parseSceneText(sphereScene(1.0, std::string(kBruteforceWindow) + "step_mm = 0.5\n"), "s.toml", ""); },
                       {"s.toml:", "\"ball\"", "InitIsoBruteforce", "'step'", "'step_mm'", "not both"});
  test::expectBadInput([&] { parseSceneText(both("ControlPopulation", "spacing = 0.01\nspacing_mm = 0.5\n"), "s.toml", ""); },
                       {"s.toml:", "ControlPopulation", "'spacing'", "'spacing_mm'", "not both"});
  test::expectBadInput([&] { parseSceneText(both("DistributeFloaters", "sigma = 0.01\nsigma_mm = 0.5\n"), "s.toml", ""); },
                       {"s.toml:", "DistributeFloaters", "'sigma'", "'sigma_mm'", "not both"});
  test::expectBadInput([&] { parseSceneText(both("ControlPopulation", "spacing_mm = -1\n"), "s.toml", ""); },
                       {"s.toml:", "'spacing_mm' must be positive"});
}

TEST(PageSpacing, PageFormWithoutAViewIsRefused) {
  const Volume vol(makePhantom(PhantomShape::Sphere, 32));
  auto run = [&](const std::string& type, toml::table t) {
    Params p(&t, "bench.toml", type);
    auto b = makeBehaviour(type, p);
    Session session;
    b->prepare(vol, session.limits());
    RunContext ctx{session, vol};  // no view: pageMmPerUnit = 0
    Swarm s;
    b->init(s, ctx);
  };
  test::expectBadInput([&] { run("InitIsoBruteforce", toml::table{{"iso", 127.5}, {"step_mm", 0.5}}); },
                       {"bench.toml", "InitIsoBruteforce", "'step_mm'", "no view"});
  test::expectBadInput([&] { run("ControlPopulation", toml::table{{"iso", 0.5}, {"spacing_mm", 0.5}}); },
                       {"bench.toml", "ControlPopulation", "'spacing_mm'", "no view"});
  test::expectBadInput([&] { run("DistributeFloaters", toml::table{{"iso", 0.5}, {"sigma_mm", 0.5}}); },
                       {"bench.toml", "DistributeFloaters", "'sigma_mm'", "no view"});
}

TEST(PageSpacing, StepMmPastTheLimitsNamesAStepMmThatFits) {
  // 0.005 mm at this view is far below a voxel: refused before the lattice
  // is walked, with the page step that would fit.
  test::expectBadInput([] { test::runSceneText(sphereScene(1.0, "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\n"
                                                               "iso = 127.5\nstep_mm = 0.0005\n")); },
                       {"test.toml:", "'step_mm' 0.0005", "window units", "step_mm ", "would fit"});
}
