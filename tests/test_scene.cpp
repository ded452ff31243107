// The scene parser: a valid scene builds and runs; misspelt keys, missing
// fields and bad values are errors that carry file:line.
#include "scene/runner.h"
#include "test_support.h"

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

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(Scene, ValidSceneParsesAndRuns) {
  Scene s = parseSceneText(kValid, "valid.toml", "/tmp");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.volume.phantom, "sphere");
  EXPECT_DOUBLE_EQ(s.camera.azimuthDeg, 20.0);
  ASSERT_EQ(s.swarms.size(), 1u);
  EXPECT_EQ(s.swarms[0].style.name, "ball");
  EXPECT_NEAR(s.swarms[0].style.colour.r, 128 / 255.0, 1e-9);
  ASSERT_EQ(s.swarms[0].script.size(), 2u);
  EXPECT_EQ(s.swarms[0].script[1].type, "Freeze");
  EXPECT_EQ(s.output.files.size(), 2u);
  Progress quiet(true);
  Volume vol = loadSceneVolume(s, quiet);
  runScripts(s, vol, RunOptions{}, quiet);
  EXPECT_GT(s.swarms[0].swarm.size(), 500u);
  Drawing d = renderView(s, vol, sceneViews(s, vol).front(), 2);
  // Roughly half the sphere faces the eye.
  EXPECT_GT(d.dotCount(), s.swarms[0].swarm.size() / 3);
  EXPECT_LT(d.dotCount(), s.swarms[0].swarm.size() * 2 / 3);
}

TEST(Scene, MisspeltKeysNameTheKeyTheTableAndTheLine) {
  test::expectBadInput([] { parseSceneText(replace(kValid, "azimuth = 20", "azimut = 20"), "s.toml", ""); },
                       {"s.toml:6", "[camera]", "unknown key 'azimut'", "azimuth"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "colour =", "color ="), "s.toml", ""); },
                       {"s.toml:14", "swarm \"ball\"", "unknown key 'color'", "colour"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "type = \"Freeze\"", "type = \"Freez\""), "s.toml", ""); },
                       {"s.toml:20", "unknown behaviour 'Freez'", "Freeze"});
  // Plugin keys are checked when the scene is parsed, before any volume loads.
  test::expectBadInput([] { parseSceneText(replace(kValid, "step = 0.04", "setp = 0.04"), "s.toml", ""); },
                       {"s.toml:18", "InitIsoBruteforce", "unknown key 'setp'"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "radius = 1.0", "raduis = 1.0"), "s.toml", ""); },
                       {"s.toml:23", "visualiser (Dots)", "unknown key 'raduis'"});
}

TEST(Scene, MissingAndInvalidFields) {
  test::expectBadInput([] { parseSceneText(replace(kValid, "[volume]\nphantom = \"sphere\"", "[volume]"), "s.toml", ""); },
                       {"s.toml", "exactly one of 'file' or 'phantom'"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "files = [\"a.svg\", \"a.png\"]", "files = [\"a.gif\"]"), "s.toml", ""); },
                       {"s.toml:9", "must end in .svg, .pdf or .png"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "[swarm.visualiser]\ntype = \"Dots\"\nradius = 1.0\n", ""), "s.toml", ""); },
                       {"s.toml", "missing [swarm.visualiser]"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "size = 32", "size = \"big\""), "s.toml", ""); },
                       {"s.toml:4", "'size' must be an integer"});
  test::expectBadInput([] { parseSceneText("seed = 1\n[volume\n", "broken.toml", ""); }, {"broken.toml:2"});
  test::expectBadInput([] { parseSceneText(replace(kValid, "colour = \"#804020\"", "colour = \"#80402\""), "s.toml", ""); },
                       {"s.toml:14", "colour"});
  Scene s = parseSceneText(replace(kValid, "iso = \"50%\"", "iso = \"150%\""), "s.toml", "");
  Progress quiet(true);
  Volume vol = loadSceneVolume(s, quiet);
  test::expectBadInput([&] { prepareScene(s, vol); }, {"s.toml:17", "outside the data range"});
}

TEST(Scene, MissingVolumeFileNamesTheSceneLineAndTheFile) {
  Scene s = parseSceneText(replace(kValid, "phantom = \"sphere\"\nsize = 32", "file = \"no/such.nrrd\""), "s.toml", "/tmp");
  Progress quiet(true);
  test::expectBadInput([&] { loadSceneVolume(s, quiet); }, {"s.toml:3", "/tmp/no/such.nrrd", "cannot open"});
}

TEST(Scene, DefaultSceneParses) {
  Scene s = parseSceneText(defaultSceneText(), "<default scene>", "");
  EXPECT_EQ(s.volume.phantom, "head");
  EXPECT_EQ(s.output.files.size(), 3u);
}
