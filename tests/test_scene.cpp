// The scene parser: a valid scene builds and runs; misspelt keys, missing
// fields and bad values are errors that carry file:line.
#include <algorithm>
#include <cmath>

#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "particles/swarm_stats.h"

using namespace vf;

namespace {
const char* kValid = R"(seed = 7
[volume]
phantom = "sphere"
size = 32
[camera]
azimuth = 20
elevation = 10
[output]
files = ["a.svg", "a.png"]
width_mm = 50
height_mm = 40
[[swarm]]
name = "ball"
colour = "#804020"
[[swarm.script]]
type = "InitIsoBruteforce"
iso = "50%"
step = 0.04
[[swarm.script]]
type = "Freeze"
[swarm.visualiser]
type = "Dots"
radius = 1.0
)";

}  // namespace

TEST(Scene, ValidSceneParsesAndRuns) {
  Scene s = parseSceneText(kValid, "valid.toml", "/tmp");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.volumes.at(0).phantom, "sphere");
  EXPECT_DOUBLE_EQ(s.camera.azimuthDeg, 20.0);
  ASSERT_EQ(s.swarms.size(), 1u);
  EXPECT_EQ(s.swarms[0].style.name, "ball");
  EXPECT_NEAR(s.swarms[0].style.colour.r, 128 / 255.0, 1e-9);
  ASSERT_EQ(s.swarms[0].script.size(), 2u);
  EXPECT_EQ(s.swarms[0].script[1].type, "Freeze");
  EXPECT_EQ(s.output.files.size(), 2u);
  Session session;
  const SceneVolumes vol = loadSceneVolumes(session, s);
  runScripts(session, s, vol, RunOptions{});
  EXPECT_GT(s.swarms[0].swarm.size(), 500u);
  Drawing d = renderView(session, s, vol, sceneViews(s, vol).front(), 2);
  // Roughly half the sphere faces the eye.
  EXPECT_GT(d.dotCount(), s.swarms[0].swarm.size() / 3);
  EXPECT_LT(d.dotCount(), s.swarms[0].swarm.size() * 2 / 3);
}

TEST(Scene, EveryErrorIsOnePrintableLine) {
  // Parse errors quote the text they stopped at, which may hold line breaks
  // (found by the scene fuzz target); the message must stay one line.
  try {
    badInput("scene.toml:3", "expected a value, saw 'x\ny\r\tz\x01'");
    FAIL() << "badInput returned";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find_first_of("\n\r\t\x01"), std::string::npos) << m;
    EXPECT_NE(m.find("x y  z?"), std::string::npos) << m;
  }
  try {
    parseSceneText("seed = 1\nname = \"abc\n\"\n", "bad.toml", "");
    FAIL() << "an unterminated string parsed";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.toml:"), std::string::npos) << e.what();
  }
}

TEST(Scene, MisspeltKeysNameTheKeyTheTableAndTheLine) {
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "azimuth = 20", "azimut = 20"), "s.toml", ""); },
                       {"s.toml:6", "[camera]", "unknown key 'azimut'", "azimuth"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "colour =", "color ="), "s.toml", ""); },
                       {"s.toml:14", "swarm \"ball\"", "unknown key 'color'", "colour"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "type = \"Freeze\"", "type = \"Freez\""), "s.toml", ""); },
                       {"s.toml:20", "unknown behaviour 'Freez'", "Freeze"});
  // Plugin keys are checked when the scene is parsed, before any volume loads.
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "step = 0.04", "setp = 0.04"), "s.toml", ""); },
                       {"s.toml:18", "InitIsoBruteforce", "unknown key 'setp'"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "radius = 1.0", "raduis = 1.0"), "s.toml", ""); },
                       {"s.toml:23", "visualiser (Dots)", "unknown key 'raduis'"});
}

TEST(Scene, MissingAndInvalidFields) {
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "[volume]\nphantom = \"sphere\"", "[volume]"), "s.toml", ""); },
                       {"s.toml", "exactly one of 'file', 'phantom'"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "files = [\"a.svg\", \"a.png\"]", "files = [\"a.gif\"]"), "s.toml", ""); },
                       {"s.toml:9", "must end in .svg, .pdf or .png"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "[swarm.visualiser]\ntype = \"Dots\"\nradius = 1.0\n", ""), "s.toml", ""); },
                       {"s.toml", "missing [swarm.visualiser]"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "size = 32", "size = \"big\""), "s.toml", ""); },
                       {"s.toml:4", "'size' must be an integer"});
  test::expectBadInput([] { parseSceneText("seed = 1\n[volume\n", "broken.toml", ""); }, {"broken.toml:2"});
  test::expectBadInput([] { parseSceneText(test::replaceOnce(kValid, "colour = \"#804020\"", "colour = \"#80402\""), "s.toml", ""); },
                       {"s.toml:14", "colour"});
  Scene s = parseSceneText(test::replaceOnce(kValid, "iso = \"50%\"", "iso = \"150%\""), "s.toml", "");
  Session session;
  const SceneVolumes vol = loadSceneVolumes(session, s);
  test::expectBadInput([&] { prepareScene(s, vol, session.limits()); }, {"s.toml:17", "outside the data range"});
}

TEST(Scene, MissingVolumeFileNamesTheSceneLineAndTheFile) {
  Scene s = parseSceneText(test::replaceOnce(kValid, "phantom = \"sphere\"\nsize = 32", "file = \"no/such.nrrd\""), "s.toml", "/tmp");
  Session session;
  test::expectBadInput([&] { loadSceneVolumes(session, s); }, {"s.toml:3", "/tmp/no/such.nrrd", "not found"});
}

TEST(Scene, DefaultSceneParses) {
  Scene s = parseSceneText(defaultSceneText(), "<default scene>", "");
  EXPECT_EQ(s.volumes.at(0).phantom, "head");
  EXPECT_EQ(s.output.files.size(), 3u);
}

// issue 10 §4: on an MRI-like volume whose background is exactly 0, a
// lattice step coarser than a voxel used to put flies inside the flat
// background (linear interpolation along an edge that runs from the plateau
// into tissue), where ∇F = 0 and no behaviour could move them: surface
// errors of many voxels (inf here). Every fly must now be on the surface.
TEST(Scene, LocationNextToAFlatZeroBackgroundStaysOnTheSurface) {
  const std::string dir = test::scratchDir();
  const int n = 40;
  std::string voxels(size_t(n * n * n), '\0');
  const double c = 0.5 * (n - 1), R = 12.0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        voxels[size_t((z * n + y) * n + x)] = char(uint8_t(std::lround(170.0 * std::clamp(R - r + 0.5, 0.0, 1.0))));
      }
  test::writeText(dir + "/ball.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 40 40 40\nencoding: raw\n\n" + voxels);
  for (double step : {0.02, 0.06, 0.1}) {
    SCOPED_TRACE(step);
    test::RanScene ran = test::runSceneText("[volume]\nfile = \"" + dir + "/ball.nrrd\"\n[output]\nfiles = [\"a.svg\"]\n"
                                            "[[swarm]]\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 9\nstep = " +
                                            std::to_string(step) + "\n[swarm.visualiser]\ntype = \"Dots\"\n");
    const Swarm& s = ran.scene.swarms[0].swarm;
    ASSERT_GT(s.size(), 50u);
    EXPECT_EQ(countOffSurface(s, ran.volume(), s.isoNormalised, 0.25), 0u);
    double worst = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d p(s.position[i]);
      const double g = ran.volume().gradient(p).length() * ran.volume().meanVoxelInWindow();
      worst = std::max(worst, std::abs(ran.volume().value(p) - s.isoNormalised) / g);
    }
    EXPECT_LT(worst, 0.05) << "surface error in voxels";
  }
}

TEST(Scene, OffSurfaceCountFindsFliesStrandedOnAPlateau) {
  test::RanScene ran = test::runSceneText(
      "[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"a.svg\"]\n[[swarm]]\n[[swarm.script]]\n"
      "type = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.05\n[swarm.visualiser]\ntype = \"Dots\"\n");
  Swarm s = ran.scene.swarms[0].swarm;
  EXPECT_EQ(countOffSurface(s, ran.volume(), s.isoNormalised), 0u);
  s.add(Vec3f(0.02f, 0.02f, 0.02f), Vec3f(1, 0, 0), 0.5f);  // a corner of the window, far from the sphere
  s.add(Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0, 0, 1), 0.5f);     // its centre
  EXPECT_EQ(countOffSurface(s, ran.volume(), s.isoNormalised), 2u);
}

// On the chest CT every located fly is on its surface (the sample's skin at
// iso 12 borders air, and the scan's cut faces touch the window boundary).
TEST(Scene, LocatedFliesOfARealScanAreAllOnTheSurface) {
  VF_REQUIRE_SHARED(lidc, "LIDC2.mha");
  test::RanScene ran = test::runSceneText("[volume]\nfile = \"" + lidc + "\"\n[output]\nfiles = [\"a.svg\"]\n"
                                          "[[swarm]]\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 12\n"
                                          "step = 0.005\n[swarm.visualiser]\ntype = \"Dots\"\n");
  const Swarm& s = ran.scene.swarms[0].swarm;
  ASSERT_GT(s.size(), 500000u);
  EXPECT_EQ(countOffSurface(s, ran.volume(), s.isoNormalised, 1.0), 0u);
}
