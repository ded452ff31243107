// Issue 23 §3: a turntable runs the scripts once and renders a sweep of
// views; its first frame is what `render` draws, frames do not depend on how
// many are drawn at once, and stipples attached to flies persist from frame
// to frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "animation/turntable.h"
#include "animation/video.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

const char* kScene = R"(seed = 3
[volume]
phantom = "torus"
size = 64
[camera]
azimuth = 30
elevation = 10
[output]
files = ["t.png", "t.svg"]
width_mm = 60
height_mm = 60
dpi = 100
[animation]
frames = 4
degrees = 20
video = false
[[swarm]]
name = "torus"
filter = true
[[swarm.script]]
type = "InitIsoBruteforce"
iso = 127.5
step = 0.01
[swarm.visualiser]
type = "StippleScaled"
threshold = 1.0
)";

}  // namespace

TEST(Turntable, FirstFrameIsTheRenderAndFramesAreTheSameHoweverManyRunAtOnce) {
  const fs::path dir = fs::path(vf::test::scratchDir()) / "turntable";
  fs::remove_all(dir);
  fs::create_directories(dir);
  vf::test::writeText((dir / "t.toml").string(), kScene);
  const std::string scene = (dir / "t.toml").string();
  auto one = vf::test::runCli("turntable " + scene + " --quiet --svg --parallel-frames 1 --out " + (dir / "a").string());
  ASSERT_EQ(one.code, 0) << one.err;
  auto two = vf::test::runCli("turntable " + scene + " --quiet --svg --parallel-frames 2 --out " + (dir / "b").string());
  ASSERT_EQ(two.code, 0) << two.err;
  auto render = vf::test::runCli("render " + scene + " --quiet --out " + (dir / "r").string());
  ASSERT_EQ(render.code, 0) << render.err;

  for (int k = 1; k <= 4; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", k);
    ASSERT_TRUE(fs::exists(dir / "a" / name)) << name;
    EXPECT_EQ(vf::test::readText(dir / "a" / name), vf::test::readText(dir / "b" / name)) << name << " differs between 1 and 2 at a time";
  }
  EXPECT_FALSE(fs::exists(dir / "a" / "frame_0005.png"));
  EXPECT_EQ(vf::test::readText(dir / "a" / "frame_0001.svg"), vf::test::readText(dir / "r" / "t.svg")) << "frame 1 is the scene's own view";
  EXPECT_NE(vf::test::readText(dir / "a" / "frame_0001.svg"), vf::test::readText(dir / "a" / "frame_0002.svg")) << "the camera turned";

  const auto j = nlohmann::json::parse(vf::test::readText(dir / "a" / "turntable.json"));
  EXPECT_EQ(j["frames"], 4);
  ASSERT_EQ(j["coherence"]["torus"].size(), 3u) << "one number per consecutive pair";
  for (const auto& c : j["coherence"]["torus"]) {
    EXPECT_GE(c.get<double>(), 0.9) << "stipples attached to flies persist over 5 degrees";
    EXPECT_LE(c.get<double>(), 1.0);
  }
  EXPECT_GT(j["seconds_per_frame"].get<double>(), 0.0);
}

TEST(Turntable, PersistenceIsTheShareOfMarksKept) {
  EXPECT_DOUBLE_EQ(vf::persistence({1, 2, 3, 4}, {2, 4, 9}), 0.5);
  EXPECT_DOUBLE_EQ(vf::persistence({}, {1}), -1.0);
  EXPECT_DOUBLE_EQ(vf::persistence({5}, {}), 0.0);
}

TEST(Turntable, BadSettingsAreOneLineErrors) {
  const fs::path dir = fs::path(vf::test::scratchDir()) / "turntable-bad";
  fs::create_directories(dir);
  std::string bad = kScene;
  bad.replace(bad.find("frames = 4"), 10, "frames = 0");
  vf::test::writeText((dir / "t.toml").string(), bad);
  auto r = vf::test::runCli("turntable " + (dir / "t.toml").string() + " --quiet --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("t.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o")) << "refused before any work";
  vf::test::writeText((dir / "t.toml").string(), kScene);
  r = vf::test::runCli("turntable " + (dir / "t.toml").string() + " --no-png --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nothing to write"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("InitIsoBruteforce"), std::string::npos) << "no script ran: " << r.err;
}

TEST(Turntable, MakesAnMp4WhenFfmpegIsThere) {
  if (vf::findFfmpeg().empty()) GTEST_SKIP() << "ffmpeg not on PATH (Debian: apt install ffmpeg)";
  const fs::path dir = fs::path(vf::test::scratchDir()) / "turntable-video";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string scene = kScene;
  scene.replace(scene.find("video = false"), 13, "video = true ");
  vf::test::writeText((dir / "t.toml").string(), scene);
  auto r = vf::test::runCli("turntable " + (dir / "t.toml").string() + " --quiet --frames 3 --out " + (dir / "o").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string mp4 = vf::test::readText(dir / "o" / "turntable.mp4");
  ASSERT_GT(mp4.size(), 1000u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp") << "an MP4 container";
}
