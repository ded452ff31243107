// The run context (core/session.h): two sessions in one process share no
// state, so two scenes rendered side by side in two threads give the same
// bytes as the same scenes rendered one after the other; a session's
// resources go when it is released.
#include <algorithm>
#include <filesystem>
#include <thread>

#include "core/file_io.h"
#include "core/session.h"
#include "output/writer.h"
#include "scene/runner.h"
#include "test_support.h"
#include "volume/blurred_volume.h"
#include "volume/phantom.h"

using namespace vf;

namespace {

// Both use what used to be process-wide: the OpenCL device and its uploads
// (floaters, SmoothField; the reference path where no device opens), the
// blur cache (Curvature), the limits and the progress of their session.
const char* kStipples =
    "seed = 3\n[volume]\nphantom = \"head\"\nsize = 48\n[camera]\nazimuth = 30\nzoom = 1.3\n"
    "[output]\nfiles = [\"a.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
    "[[swarm]]\nname = \"bone\"\nfilter = true\n"
    "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = \"40%\"\nstep = 0.02\n"
    "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 5\n"
    "[swarm.visualiser]\ntype = \"StippleScaled\"\n";
const char* kHatches =
    "seed = 5\n[volume]\nphantom = \"torus\"\nsize = 40\n[camera]\nazimuth = 20\nelevation = 40\n"
    "[output]\nfiles = [\"a.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
    "[[swarm]]\nname = \"ring\"\nfilter = true\n"
    "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.02\n"
    "[[swarm.script]]\ntype = \"Curvature\"\nscale = 1.5\n"
    "[[swarm.script]]\ntype = \"SmoothField\"\nsteps = 4\n"
    "[swarm.visualiser]\ntype = \"HatchDensity\"\ndirection = \"field\"\n";

// The scene's SVG and PNG bytes, rendered in its own session.
std::vector<std::vector<uint8_t>> render(const char* text, const std::string& dir) {
  Session session;
  Scene scene = parseSceneText(text, "scene.toml", "");
  const SceneVolumes volume = loadSceneVolumes(session, scene);
  RunOptions opt;
  opt.threads = 2;
  runScripts(session, scene, volume, opt);
  const View view = sceneViews(scene, volume).front();
  const Drawing d = renderView(session, scene, volume, view, opt.threads);
  WriteOptions wo;
  wo.pngDpi = scene.output.dpi;
  wo.limits = session.limits();
  std::vector<std::vector<uint8_t>> out;
  for (const char* name : {"a.svg", "a.png"}) {
    writeDrawing(d, dir + "/" + name, wo);
    out.push_back(readFileBytes(dir + "/" + name, session.limits()));
  }
  return out;
}

}  // namespace

TEST(Session, TwoScenesInTwoThreadsMatchThemOneAfterTheOther) {
  const std::string dir = test::scratchDir();
  for (const char* sub : {"/s1", "/h1", "/s2", "/h2"}) std::filesystem::create_directories(dir + sub);
  const auto stipples = render(kStipples, dir + "/s1");
  const auto hatches = render(kHatches, dir + "/h1");
  ASSERT_GT(stipples[0].size(), 1000u);
  ASSERT_GT(hatches[0].size(), 1000u);
  std::vector<std::vector<uint8_t>> s2, h2;
  std::thread a([&] { s2 = render(kStipples, dir + "/s2"); });
  std::thread b([&] { h2 = render(kHatches, dir + "/h2"); });
  a.join();
  b.join();
  EXPECT_EQ(s2, stipples);
  EXPECT_EQ(h2, hatches);
}

TEST(Session, ReleaseDropsEveryResourceAndTheSessionStaysUsable) {
  Session session;
  const Volume v(makePhantom(PhantomShape::Sphere, 16));
  auto blurred = blurredVolume(session, v, 1.0, 1);
  EXPECT_EQ(blurCacheSize(session), 1u);
  EXPECT_GE(session.resourceCount(), 1u);
  session.release();
  EXPECT_EQ(session.resourceCount(), 0u);
  const BlurredVolume fresh(v, 1.0, 1);
  EXPECT_TRUE(std::equal(fresh.data(), fresh.data() + 16 * 16 * 16, blurred->data())) << "a held copy outlives the release";
  bool computed = false;
  blurredVolume(session, v, 1.0, 1, &computed);
  EXPECT_TRUE(computed) << "a released session blurs again";
}

TEST(Session, LimitsTakeTheirDefaultsAndInterruptionIsPerSession) {
  Session defaults, small(ResourceLimits{uint64_t(1) << 20, 10});
  EXPECT_EQ(defaults.limits().maxMemory, physicalMemory() / 2);
  EXPECT_EQ(small.limits().maxParticles, 10u);
  test::expectBadInput([&] { small.limits().checkParticles("the swarm", 11, ""); }, {"--max-particles limit of 10"});
  small.interrupt();
  EXPECT_TRUE(small.interrupted());
  EXPECT_FALSE(defaults.interrupted());
  EXPECT_THROW(small.throwIfInterrupted("the test"), Error);
  small.clearInterrupt();
  EXPECT_NO_THROW(small.throwIfInterrupted("the test"));
}
