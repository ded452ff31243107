// The visibility stage in scenes: filtering swarms hide each other and
// themselves, unfiltered ones neither hide nor are hidden, the result agrees
// with the Embree truth, is the same for any thread count, and bad settings
// are clear errors.
#include <cstdio>
#include <limits>

#include <toml++/toml.h>

#include "core/file_io.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "view/agreement.h"
#include "view/ray_truth.h"
#include "view/visibility.h"

using namespace vf;

namespace {

// The phantom head with its skin (iso 40) and bone (iso 200) as two swarms
// (tests/scene_support.h); `extra` starts at line 13.
std::string headScene(bool skinFilters, bool boneFilters, const std::string& extra = "") {
  test::HeadScene h;
  h.extra = extra;
  h.swarms[0].filter = skinFilters ? "true" : "false";
  h.swarms[1].filter = boneFilters ? "true" : "false";
  return test::headSceneText(h);
}

using Ran = test::RanScene;

Ran runScene(const std::string& text, int threads = 2) {
  return test::runSceneText(text, threads, Backend::Auto, "head.toml");
}


}  // namespace

TEST(Visibility, SkullIsHiddenBehindSkinWhenBothFilter) {
  Ran r = runScene(headScene(true, true));
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  ASSERT_EQ(seen.labels.size(), 2u);
  EXPECT_GT(test::seenFraction(seen.labels[0]), 0.8) << "most front-facing skin is seen";
  EXPECT_LT(test::seenFraction(seen.labels[1]), 0.03) << "the skull lies inside the skin";
  // Drawn: the bone swarm contributes (almost) no dots.
  Drawing d = visualise(*r.session, r.scene, r.volumes, view, seen);
  ASSERT_EQ(d.layers.size(), 2u);
  EXPECT_LT(test::layerMarks(d, 1).size(), r.scene.swarms[1].swarm.size() / 50);
}

TEST(Visibility, SkullShowsThroughSkinThatDoesNotFilter) {
  Ran r = runScene(headScene(false, true));
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  EXPECT_TRUE(seen.labels[0].empty()) << "an unfiltered swarm gets no labels";
  EXPECT_GT(test::seenFraction(seen.labels[1]), 0.5) << "the skull only hides itself now";
  Drawing d = visualise(*r.session, r.scene, r.volumes, view, seen);
  EXPECT_GT(test::layerMarks(d, 1).size(), r.scene.swarms[1].swarm.size() / 5);
}

TEST(Visibility, PeelingLabelsTheSkullAsTheSecondSurface) {
  Ran r = runScene(headScene(true, true, "[visibility]\nresolution = 512\n"));
  r.scene.swarms[0].filter.layers = 3;
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  size_t second = 0, front = 0;
  for (uint8_t l : seen.labels[1]) {
    front += l != kNotDrawn;
    second += l == 2;
  }
  EXPECT_GT(double(second) / double(front), 0.5) << "behind the skin, the skull's front is the next layer";
}

TEST(Visibility, DotsDrawPeeledSurfacesFaintlyWhenAsked) {
  std::string text = headScene(true, true);
  text.replace(text.find("filter = true"), 13, "filter = true\n[swarm.visibility]\nlayers = 2");
  ASSERT_NE(text.rfind("type = \"Dots\""), std::string::npos);
  text.insert(text.rfind("type = \"Dots\"") + 13, "\nbehind_opacity = 0.25");
  Ran r = runScene(text);
  const View view = sceneViews(r.scene, r.volumes).front();
  Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  size_t faint = 0, full = 0;
  for (const Mark& dot : test::layerMarks(d, 1)) (std::abs(dot.colour.a - 0.25) < 1e-9 ? faint : full) += 1;
  EXPECT_GT(faint, r.scene.swarms[1].swarm.size() / 5) << "the skull behind the skin, faint";
  EXPECT_LT(full, faint / 10) << "hardly any of it on the first surface";
  for (const Mark& dot : test::layerMarks(d, 0)) EXPECT_DOUBLE_EQ(dot.colour.a, 1.0);
}

TEST(Visibility, AgreesWithTheEmbreeTruthOnThePhantom) {
  Ran r = runScene(headScene(true, true));
  std::vector<double> isos{r.scene.swarms[0].swarm.isoNormalised, r.scene.swarms[1].swarm.isoNormalised};
  IsoSurfaceTruth truth(*r.session, r.volume(), isos, 2);
  for (double az : {0.0, 120.0, 250.0}) {
    CameraSettings cs = r.scene.camera;
    cs.azimuthDeg = az;
    const View view = makeView("v", cs, r.scene.output.page(), r.volume());
    const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
    const auto& skin = r.scene.swarms[0].swarm;
    const auto t = truth.visible(skin.position, truthCandidates(seen.labels[0]), view.camera,
                                 defaultTruthTolerance(r.volume()), 2);
    const Agreement a = compareVisibility(seen.labels[0], t);
    std::printf("phantom skin, azimuth %.0f: precision %.4f recall %.4f (%zu front-facing)\n", az, a.precision(), a.recall(), a.frontFacing);
    EXPECT_GT(a.frontFacing, 1000u);
    EXPECT_GE(a.precision(), 0.97) << "azimuth " << az;
    EXPECT_GE(a.recall(), 0.95) << "azimuth " << az;
  }
}

// A skin located at a coarse step has too few flies for its cones to cover
// it: with cones alone (the thesis's method) the skull shows through the
// gaps; the near-field check walks each skull fly's line of sight through the
// skin's trilinear surface, which hides it however few flies the skin has.
TEST(Visibility, NearFieldHidesWhatTooFewFliesCannotCover) {
  std::string text = headScene(true, true);
  text.replace(text.find("step = 0.012"), 12, "step = 0.06");
  Ran r = runScene(text);
  ASSERT_LT(r.scene.swarms[0].swarm.size(), r.scene.swarms[1].swarm.size() / 4) << "the skin should be sparse";
  const View view = sceneViews(r.scene, r.volumes).front();
  for (auto& s : r.scene.swarms) {
    s.filter.nearField = 0.0;
    s.filter.slack = 0.0;
  }
  const double conesAlone = test::seenFraction(sceneVisibility(*r.session, r.scene, r.volumes, view, 2).labels[1]);
  for (auto& s : r.scene.swarms) s.filter.nearField = 64.0;  // reaches from the skull to the skin
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  const double checked = test::seenFraction(seen.labels[1]);
  std::printf("skull seen through a sparse skin: %.3f with cones alone, %.4f with the near-field check (%.3f s)\n",
              conesAlone, checked, seen.nearSeconds);
  EXPECT_GT(conesAlone, 0.05) << "the sparse skin's cones should leave gaps";
  EXPECT_LT(checked, 0.002);
  // Peeling: what the check hides lies under one surface.
  for (auto& s : r.scene.swarms) s.filter.layers = 2;
  const ViewVisibility peeled = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  size_t first = 0, hiddenByCheck = 0;
  for (size_t k = 0; k < peeled.labels[1].size(); ++k) first += peeled.labels[1][k] == 1;
  for (size_t k = 0; k < seen.labels[1].size(); ++k)
    hiddenByCheck += seen.labels[1][k] == kOccludedDeeper && peeled.labels[1][k] == 2;
  EXPECT_EQ(first, 0u) << "nothing of the skull on the first surface";
  EXPECT_GT(hiddenByCheck, 0u);
}

// The check's length: the voxels asked for, and never less than the depth
// a slack admits a fly behind its occluder's cone.
TEST(Visibility, NearFieldLengthCoversTheSlack) {
  FilterSettings f;
  f.nearField = 10;
  f.slack = 2;
  f.length = 4;
  EXPECT_DOUBLE_EQ(nearFieldLength(f, 0.01, 0.004), 0.06) << "(2 + 4) spacings beat 10 voxels";
  EXPECT_DOUBLE_EQ(nearFieldLength(f, 0.001, 0.004), 0.04);
  f.nearField = 0;
  EXPECT_DOUBLE_EQ(nearFieldLength(f, 0.01, 0.004), 0.0) << "0 turns the check off";
  f = FilterSettings{};
  EXPECT_DOUBLE_EQ(nearFieldLength(f, 0.0, 0.004), kDefaultNearFieldVoxels * 0.004);
}

TEST(Visibility, RendersAreByteIdenticalAcrossRunsAndThreads) {
  const std::string text = headScene(true, true);
  std::vector<std::string> svgs;
  for (int threads : {1, 2, 2}) {
    Ran r = runScene(text, threads);
    const View view = sceneViews(r.scene, r.volumes).front();
    const std::string dir = test::scratchDir();
    RunOptions opt;
    opt.outDir = dir;
    writeOutputs(*r.session, r.scene, renderView(*r.session, r.scene, r.volumes, view, threads), opt);
    svgs.push_back(readFileText(dir + "/head.svg"));
  }
  EXPECT_GT(svgs[0].size(), 10000u);
  EXPECT_TRUE(svgs[0] == svgs[1]) << "1 and 2 threads differ";
  EXPECT_TRUE(svgs[1] == svgs[2]) << "two runs differ";
}

TEST(Visibility, LabelsDoNotDependOnThreads) {
  Ran a = runScene(headScene(true, true), 1), b = runScene(headScene(true, true), 2);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(a.scene.swarms[i].swarm.position == b.scene.swarms[i].swarm.position) << "flies differ, swarm " << i;
  }
  const View va = sceneViews(a.scene, a.volumes).front();
  const auto la = sceneVisibility(*a.session, a.scene, a.volumes, va, 1), lb = sceneVisibility(*a.session, a.scene, a.volumes, va, 2), lc = sceneVisibility(*a.session, a.scene, a.volumes, va, 3);
  EXPECT_TRUE(la.labels == lb.labels);
  EXPECT_TRUE(la.labels == lc.labels);
}

TEST(Visibility, BadSettingsAreClearErrors) {
  test::expectBadInput([] { parseSceneText(headScene(true, true, "[visibility]\nresolution = 4\n"), "h.toml", ""); },
                       {"h.toml:14", "[visibility]", "'resolution'"});
  test::expectBadInput([] { parseSceneText(headScene(true, true, "[visibility]\nresoluton = 512\n"), "h.toml", ""); },
                       {"h.toml:14", "unknown key 'resoluton'", "resolution"});
  std::string text = headScene(true, true);
  text.replace(text.find("filter = true"), 13, "filter = true\n[swarm.visibility]\nraduis = 1.5");
  test::expectBadInput([&] { parseSceneText(text, "h.toml", ""); }, {"swarm \"skin\" visibility", "unknown key 'raduis'"});
  text = headScene(true, true);
  text.replace(text.find("filter = true"), 13, "filter = true\n[swarm.visibility]\ntriangles = 2");
  test::expectBadInput([&] { parseSceneText(text, "h.toml", ""); }, {"'triangles' must be 3..64"});
  text = headScene(true, true);
  text.replace(text.find("filter = true"), 13, "filter = true\n[swarm.visibility]\nnear_field = -1");
  test::expectBadInput([&] { parseSceneText(text, "h.toml", ""); }, {"swarm \"skin\" visibility", "'near_field'"});
  text = headScene(true, true);
  text.replace(text.find("filter = true"), 13, "filter = true\n[swarm.visibility]\ncones = \"never\"");
  test::expectBadInput([&] { parseSceneText(text, "h.toml", ""); }, {"swarm \"skin\" visibility", "'cones'", "\"never\""});
}

// Issue 35 §2: with the whole line of sight walked for every fly, the cones
// would only pre-select the walk's flies, so by default they are not drawn;
// they still are wherever they decide something. Skipping them only ever
// shows flies they hid (never hides one), and those are few.
TEST(Visibility, ConesAreDrawnOnlyWhereTheyDecide) {
  Ran r = runScene(headScene(true, true));
  auto decide = [&](auto&& change) {
    std::vector<const Swarm*> swarms;
    std::vector<FilterSettings> filters;
    for (const auto& s : r.scene.swarms) {
      swarms.push_back(&s.swarm);
      filters.push_back(s.filter);
    }
    change(filters);
    return conesDecide(swarms, filters, &r.volume());
  };
  EXPECT_FALSE(decide([](auto&) {}));
  EXPECT_TRUE(decide([](auto& f) { f[1].cones = FilterSettings::Cones::Always; }));
  EXPECT_TRUE(decide([](auto& f) { f[0].layers = 2; }));
  EXPECT_TRUE(decide([](auto& f) { f[0].keepDepths = true; }));
  EXPECT_TRUE(decide([](auto& f) { f[1].nearField = 24; }));
  EXPECT_FALSE(decide([](auto& f) { f[1].nearField = std::numeric_limits<double>::infinity(); }));
  EXPECT_FALSE(decide([](auto& f) { f[1].enabled = false, f[1].layers = 3; })) << "a swarm that does not filter";
  std::vector<const Swarm*> bare{&r.scene.swarms[0].swarm};
  EXPECT_TRUE(conesDecide(bare, {r.scene.swarms[0].filter}, SwarmSurfaces{})) << "no volume to walk";
  const std::vector<FilterSettings> original{r.scene.swarms[0].filter, r.scene.swarms[1].filter};

  for (double az : {0.0, 120.0, 250.0}) {
    CameraSettings cs = r.scene.camera;
    cs.azimuthDeg = az;
    const View view = makeView("v", cs, r.scene.output.page(), r.volume());
    const ViewVisibility autoSeen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
    for (auto& s : r.scene.swarms) s.filter.cones = FilterSettings::Cones::Always;
    const ViewVisibility always = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
    for (auto& s : r.scene.swarms) s.filter.cones = FilterSettings::Cones::Auto;
    for (size_t k = 0; k < 2; ++k) {
      size_t more = 0, fewer = 0, front = 0;
      for (size_t i = 0; i < always.labels[k].size(); ++i) {
        front += always.labels[k][i] != kNotDrawn;
        ASSERT_EQ(always.labels[k][i] == kNotDrawn, autoSeen.labels[k][i] == kNotDrawn);
        more += autoSeen.labels[k][i] == 1 && always.labels[k][i] != 1;
        fewer += autoSeen.labels[k][i] != 1 && always.labels[k][i] == 1;
      }
      std::printf("azimuth %.0f swarm %zu: %zu front-facing, %zu more seen without cones\n", az, k, front, more);
      EXPECT_EQ(fewer, 0u) << "azimuth " << az;
      EXPECT_LE(double(more), 0.01 * double(front)) << "azimuth " << az;
    }
    // Cones wide enough to hide half the skin change nothing unless drawn.
    for (auto& s : r.scene.swarms) {
      s.filter.radius = 20;
      s.filter.slack = 0;
    }
    EXPECT_EQ(sceneVisibility(*r.session, r.scene, r.volumes, view, 2).labels, autoSeen.labels);
    for (auto& s : r.scene.swarms) s.filter.cones = FilterSettings::Cones::Always;
    const double wide = test::seenFraction(sceneVisibility(*r.session, r.scene, r.volumes, view, 2).labels[0]);
    EXPECT_LT(wide, 0.8 * test::seenFraction(autoSeen.labels[0])) << "azimuth " << az;
    for (size_t k = 0; k < 2; ++k) r.scene.swarms[k].filter = original[k];
  }
}

TEST(Visibility, EyeInsideTheDataIsAClearError) {
  Ran r = runScene(headScene(true, true));
  CameraSettings cs = r.scene.camera;
  cs.perspective = true;
  cs.distance = 0.1;  // the eye sits inside the head
  const View view = makeView("inside", cs, r.scene.output.page(), r.volume());
  test::expectBadInput([&] { sceneVisibility(*r.session, r.scene, r.volumes, view, 2); }, {"eye"});
}
