// Issue 24 groundwork: a scene can take a volume its caller already holds in
// memory (what the Python module's Volume.from_numpy hands over), and draws
// from it the same bytes as from the same volume in a file.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/session.h"
#include "output/writer.h"
#include "scene/runner.h"
#include "test_support.h"
#include "volume/phantom.h"

namespace fs = std::filesystem;
using namespace vf;

namespace {

const char* kScene = R"(seed = 4
[volume]
file = "FILE"
[output]
files = ["p.svg"]
width_mm = 40
height_mm = 40
[[swarm]]
name = "ball"
filter = true
[[swarm.script]]
type = "InitIsoBruteforce"
iso = 127.5
step = 0.03
[swarm.visualiser]
type = "StippleScaled"
)";

std::string render(Scene scene, const fs::path& out) {
  Session session;
  RunOptions opt;
  opt.outDir = out.string();
  opt.threads = 2;
  const SceneVolumes volumes = loadSceneVolumes(session, scene, 2);
  runScripts(session, scene, volumes, opt);
  const View view = sceneViews(scene, volumes).front();
  const Drawing d = renderView(session, scene, volumes, view, 2);
  writeOutputs(session, scene, d, opt);
  return test::readText(out / "p.svg");
}

}  // namespace

TEST(ProvidedVolume, DrawsWhatTheSameVolumeInAFileDraws) {
  const fs::path dir = fs::path(test::scratchDir()) / "provided-volume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto made = test::runCli("phantom --shape sphere --size 40 -o " + (dir / "ball.vdb").string());
  ASSERT_EQ(made.code, 0) << made.err;

  std::string text = kScene;
  text.replace(text.find("FILE"), 4, (dir / "ball.vdb").string());
  const std::string fromFile = render(parseSceneText(text, "file.toml", dir.string()), dir / "a");
  ASSERT_NE(fromFile.find("<svg"), std::string::npos);

  Scene memory = parseSceneText(kScene, "memory.toml", dir.string());
  memory.volumes[0].provided = std::make_shared<const VoxelData>(makePhantom(PhantomShape::Sphere, 40, 1));
  EXPECT_EQ(render(std::move(memory), dir / "b"), fromFile);
}
