// Stippling on a real scan (bonsai.vti): the rules hold on flies made from
// real data by the whole pipeline, not only on hand-built swarms. Skips when
// ../shared/data is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/file_io.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "styles/stipple_shading.h"
#include "output/writer.h"

using namespace vf;

namespace {

using Ran = test::RanScene;

std::string bonsaiScene(const std::string& file, const std::string& visualiser) {
  return "seed = 4\n[volume]\nfile = \"" + file +
         "\"\n[camera]\nazimuth = 120\nroll = -90\n[output]\nfiles = [\"b.svg\", \"b.pdf\", \"b.png\"]\n"
         "width_mm = 80\nheight_mm = 80\ndpi = 100\n"
         "[[swarm]]\nname = \"bonsai\"\nfilter = true\n"
         "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 50\nstep = 0.012\n"
         "[swarm.visualiser]\n" + visualiser + "\n";
}

Ran run(const std::string& text) { return test::runSceneText(text, 2, Backend::Auto, "bonsai.toml"); }

// The light of every fly the view sees.
std::vector<double> seenLight(const Ran& r, const View& view, const ViewVisibility& seen) {
  std::vector<double> out;
  const Swarm& s = r.scene.swarms[0].swarm;
  for (size_t i = 0; i < s.size(); ++i) {
    if (seen.labels[0][i] != 1) continue;
    const Vec3d p(s.position[i]);
    const auto q = view.camera.project(p);
    if (q.x < 0 || q.y < 0 || q.x > view.camera.pageWidth() || q.y > view.camera.pageHeight()) continue;
    out.push_back(view.light.diffuse(Vec3d(s.normal[i]), p, view.camera));
  }
  return out;
}

// The bonsai drawn by `visualiser` in its one view, what that view sees and
// the light of the flies it sees. Built in place: the view is r's.
struct SeenBonsai {
  Ran r;
  View view;
  ViewVisibility seen;
  std::vector<double> light;

  SeenBonsai(const std::string& bonsai, const std::string& visualiser)
      : r(run(bonsaiScene(bonsai, visualiser))),
        view(sceneViews(r.scene, r.volumes).front()),
        seen(sceneVisibility(*r.session, r.scene, r.volumes, view, 2)),
        light(seenLight(r, view, seen)) {}
};

Drawing draw(const SeenBonsai& b) { return visualise(*b.r.session, b.r.scene, b.r.volumes, b.view, b.seen); }

}  // namespace

TEST(StippleScans, ScaledThresholdKeepsExactlyTheFliesNoBrighterThanIt) {
  VF_REQUIRE_SHARED(bonsai, "bonsai.vti");
  const SeenBonsai b(bonsai, "type = \"StippleScaled\"\nthreshold = 0.6");
  const std::vector<double>& light = b.light;
  ASSERT_GT(light.size(), 3000u);
  size_t expected = 0;
  for (double l : light) expected += l <= 0.6 && scaledStippleFactor(l, 0.5) * 1.0 > 0;
  const Drawing d = draw(b);
  // Dots of flies whose centre is just off the printable box but whose
  // radius reaches in are kept too, so allow a handful more.
  EXPECT_GE(d.dotCount(), expected);
  EXPECT_LE(d.dotCount(), expected + expected / 100);
  EXPECT_LT(double(d.dotCount()), 0.95 * double(light.size())) << "the threshold removed the bright flies";
}

TEST(StippleScans, DensityDrawsTheExpectedFractionOfTheSeenFlies) {
  VF_REQUIRE_SHARED(bonsai, "bonsai.vti");
  const SeenBonsai b(bonsai, "type = \"StippleDensity\"\npower = 1.0");
  ASSERT_GT(b.light.size(), 3000u);
  double expected = 0;
  for (double l : b.light) expected += 1.0 - l;  // P(v > L) for v uniform in [0, 1)
  const Drawing d = draw(b);
  EXPECT_NEAR(double(d.dotCount()) / expected, 1.0, 0.05)
      << d.dotCount() << " dots for " << expected << " expected: the fly random values are not uniform";
}

TEST(StippleScans, RendersAreByteIdenticalAcrossRunsAndThreads) {
  VF_REQUIRE_SHARED(bonsai, "bonsai.vti");
  const std::string text = bonsaiScene(bonsai, "type = \"StippleScaled\"\nthreshold = 0.9");
  std::string first[3];
  for (int threads : {1, 2}) {
    Ran r = run(text);
    const View view = sceneViews(r.scene, r.volumes).front();
    const Drawing d = renderView(*r.session, r.scene, r.volumes, view, threads);
    const std::string dir = test::scratchDir() + "/t" + std::to_string(threads);
    std::filesystem::create_directories(dir);
    int k = 0;
    for (const char* ext : {"svg", "pdf", "png"}) {
      const std::string path = dir + "/b." + ext;
      writeDrawing(d, path, {r.scene.output.dpi});
      const std::string bytes = readFileText(path);
      if (threads == 1) first[k] = bytes;
      else EXPECT_TRUE(bytes == first[k]) << ext << " differs between 1 and 2 threads";
      ++k;
    }
  }
}
