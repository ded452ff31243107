// Hatch spacing compared across the three ways of making hatches (thesis
// 5.3, 5.3.3): plain tracing thinned to a tone, evenly spaced tracing, and
// linking the flies themselves. The figure is the gap from each hatch's
// middle to the nearest other hatch; the closing note of the contours issue
// quotes it.
#include <gtest/gtest.h>

#include <algorithm>

#include "styles/even_spacing.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

const char* kSphere =
    "seed = 2\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 20\nelevation = 10\n"
    "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
    "[[swarm]]\nname = \"ball\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\n"
    "step = 0.015\n[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 15\nbackend = \"reference\"\n";

// The swarm's link chains as hatches, each centred on its middle fly.
std::vector<HatchTracer::Hatch> linkedHatches(const Swarm& s) {
  std::vector<HatchTracer::Hatch> out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.link[i][0] != -1 || s.link[i][1] == -1) continue;
    HatchTracer::Hatch h;
    for (int32_t j = int32_t(i); j != -1 && h.points.size() <= s.size(); j = s.link[size_t(j)][1])
      h.points.push_back(Vec3d(s.position[size_t(j)]));
    h.start = h.points.size() / 2;
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace

TEST(HatchSpacing, LinkedTracedAndEvenlySpacedHatchesSideBySide) {
  test::RanScene linked = test::runSceneText(std::string(kSphere) +
                                             "[[swarm.script]]\ntype = \"LinkHatches\"\ndirection = [0, 0, 1]\n"
                                             "[[swarm.script]]\ntype = \"DistributeLinks\"\nsteps = 15\n"
                                             "[swarm.visualiser]\ntype = \"Links\"\n");
  const Swarm& s = linked.scene.swarms[0].swarm;
  const auto links = linkedHatches(s);
  ASSERT_GT(links.size(), 30u);
  double flies = 0;
  for (const auto& h : links) flies += double(h.points.size());
  const double meanLen = flies / double(links.size()) - 1.0;

  // Traced hatches of the same length from the same flies.
  HatchSettings hs;
  hs.preferred = Vec3d(0, 0, 1);
  hs.segments = std::max(2, int(meanLen));
  hs.length = 0.015;
  const HatchTracer t(s, linked.volume(), s.isoNormalised, hs, 0.015, 2);
  std::vector<size_t> order(s.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s.random[a] < s.random[b]; });
  std::vector<HatchTracer::Hatch> thinned, spaced;
  EvenSpacing even(0.03);
  for (size_t i : order) {
    if (std::abs(Vec3d(s.normal[i]).z()) > 0.9) continue;
    auto h = t.trace(i, false);
    if (thinned.size() < links.size()) thinned.push_back(h);
    if (even.accept(h)) spaced.push_back(h);
  }
  const double reach = 0.15;
  const auto l = hatchSeparation(links, reach), p = hatchSeparation(thinned, reach), e = hatchSeparation(spaced, reach);
  std::printf("sphere, gap from a hatch's middle to the nearest other hatch: linked (LinkHatches + DistributeLinks) "
              "%zu hatches of %.1f links mean %.4f CV %.3f; traced, as many picked at random %zu mean %.4f CV %.3f; "
              "evenly spaced (0.03) %zu mean %.4f CV %.3f\n",
              links.size(), meanLen, l[0], l[1], thinned.size(), p[0], p[1], spaced.size(), e[0], e[1]);
  EXPECT_LT(e[1], p[1]) << "evenly spaced tracing is more even than random thinning";
}
