// A swarm whose visualiser draws nothing, or next to nothing, says so in one
// warning line (scene/empty_drawing.h): the swarm, the visualiser, what the
// view shows of it and the parameter to change. Scenes that draw what they
// should stay silent. And the case that hid behind such an empty layer: a
// copy (copy_of) of a swarm on a derived label surface lived on the scene's
// first volume, the scan, so its contours were traced on the wrong field and
// drew nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "output/nrrd_writer.h"
#include "output/vdb_writer.h"
#include "scene/empty_drawing.h"
#include "scene/runner.h"
#include "volume/components.h"
#include "volume/phantom.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

using Ran = test::RanScene;

// The warnings of the scene's first view, drawn.
std::vector<std::string> warningsOf(const Ran& r) {
  const View view = sceneViews(r.scene, r.volumes).front();
  renderView(*r.session, r.scene, r.volumes, view, 2);
  return r.session->progress().warnings();
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string allOf(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

test::HeadScene smallHead(std::vector<test::HeadSwarm> swarms) {
  test::HeadScene h;
  h.size = 48;
  h.step = "0.015";
  h.files = R"(["head.svg"])";
  h.swarms = std::move(swarms);
  return h;
}

Ran run(const std::string& text) { return test::runSceneText(text, 2, Backend::Reference, "empty.toml"); }

// The strokes of one layer (swarm) of a drawing, as page polylines.
std::vector<std::vector<PagePoint>> strokesOf(const Drawing& d, const std::string& layer) {
  std::vector<std::vector<PagePoint>> out;
  for (size_t l = 0; l < d.layers.size(); ++l) {
    if (d.layers[l].name != layer) continue;
    for (const Mark& m : test::layerMarks(d, l)) {
      if (m.kind != Mark::Kind::Stroke) continue;
      out.emplace_back();
      for (uint32_t k = 0; k < m.count; ++k) out.back().push_back(d.marks.point(m, k));
    }
  }
  return out;
}

double inkOf(const std::vector<std::vector<PagePoint>>& strokes) {
  double len = 0;
  for (const auto& s : strokes)
    for (size_t k = 1; k < s.size(); ++k) len += std::hypot(double(s[k][0] - s[k - 1][0]), double(s[k][1] - s[k - 1][1]));
  return len;
}

// Of the points of `strokes`, the fraction within `tol` points of a segment of `ref`.
double fractionNear(const std::vector<std::vector<PagePoint>>& strokes, const std::vector<std::vector<PagePoint>>& ref, double tol) {
  size_t n = 0, near = 0;
  for (const auto& s : strokes)
    for (const PagePoint& p : s) {
      ++n;
      bool hit = false;
      for (const auto& r : ref) {
        for (size_t k = 1; k < r.size() && !hit; ++k) {
          const double ax = r[k - 1][0], ay = r[k - 1][1], dx = r[k][0] - ax, dy = r[k][1] - ay;
          const double len2 = dx * dx + dy * dy;
          const double t = len2 > 0 ? std::clamp(((p[0] - ax) * dx + (p[1] - ay) * dy) / len2, 0.0, 1.0) : 0.0;
          hit = std::hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy)) <= tol;
        }
        if (hit) break;
      }
      near += hit;
    }
  return n ? double(near) / double(n) : 0.0;
}

}  // namespace

// Five lights around the view axis: every fly the view sees is lit above 0.
test::HeadScene litHead(const std::string& visualiser) {
  test::HeadScene h = smallHead({{"skin", "40", "", "true", 0, visualiser}});
  h.extra = "[light]\ndirections = [[0, 0, 1], [0.5, 0, 1], [-0.5, 0, 1], [0, 0.5, 1], [0, -0.5, 1]]\n";
  return h;
}

TEST(EmptyDrawing, StippleScaledWithAThresholdBelowEveryLightWarnsOnce) {
  // No fly is lit 0 or darker, so threshold = 0 leaves every dot out.
  Ran r = run(test::headSceneText(litHead("type = \"StippleScaled\"\nthreshold = 0\n")));
  const auto w = warningsOf(r);
  ASSERT_EQ(w.size(), 1u) << allOf(w);
  EXPECT_TRUE(has(w[0], "swarm \"skin\"")) << w[0];
  EXPECT_TRUE(has(w[0], "StippleScaled drew no mark")) << w[0];
  EXPECT_TRUE(has(w[0], "flies seen in view \"main\"")) << w[0];
  EXPECT_TRUE(has(w[0], "raise 'threshold'")) << w[0];
  EXPECT_EQ(w[0].find('\n'), std::string::npos) << "one line: " << w[0];
}

TEST(EmptyDrawing, ASwarmHiddenWhollyByAnotherSaysNoneOfItsFliesIsSeen) {
  // The skull lies inside the skin; both filter, so the skin hides all of it.
  Ran r = run(test::headSceneText(smallHead({{"skin", "40", "", "true", 0, "type = \"Dots\"\n"},
                                             {"bone", "200", "#a02020", "true", 0, "type = \"Dots\"\n"}})));
  const auto w = warningsOf(r);
  ASSERT_EQ(w.size(), 1u) << allOf(w);
  EXPECT_TRUE(has(w[0], "swarm \"bone\": Dots drew no mark")) << w[0];
  EXPECT_TRUE(has(w[0], "none of its")) << w[0];
  EXPECT_TRUE(has(w[0], "flies is seen in view \"main\"")) << w[0];
  EXPECT_TRUE(has(w[0], "[swarm.visibility]")) << w[0];
}

TEST(EmptyDrawing, FewMarksAreCountedAgainstTheFliesSeen) {
  // The rule itself: dots against 1 % of the flies seen, an outline against
  // 1 % of the outline a round surface of that many flies has.
  Ran r = run(test::headSceneText(smallHead({{"skin", "40", "", "true", 0, "type = \"Dots\"\n"},
                                             {"outline", "40", "", "true", 0, "type = \"SilhouetteFollow\"\n"}})));
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility vis = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  auto warning = [&](size_t swarm, const MarkList& marks) {
    const SwarmSpec& spec = r.scene.swarms[swarm];
    SwarmInView in{*r.session, spec.swarm, spec.style, view, r.volume(), &vis.labels[swarm], vis.cones[swarm]};
    in.spacing = vis.spacings[swarm];
    return fewMarksWarning(in, *spec.visualiser, spec.visualiserType, marks);
  };
  size_t seen = 0;
  for (uint8_t l : vis.labels[0]) seen += l == 1;
  ASSERT_GT(seen, 1000u);
  MarkList dots;
  for (int k = 0; k < 3; ++k) dots.dot(10, 10, 1, Colour{}, 0);
  const std::string few = warning(0, dots);
  EXPECT_TRUE(has(few, "swarm \"skin\": Dots drew marks for only 3 of the " + std::to_string(seen) + " flies seen in view \"main\" (under 1 %); ")) << few;
  while (dots.size() < seen / 100 + 1) dots.dot(10, 10, 1, Colour{}, 0);
  EXPECT_EQ(warning(0, dots), "");

  // Two particle spacings of outline, of the ~2 sqrt(pi N) a round one has.
  const double step = r.scene.swarms[1].swarm.size() ? vis.spacings[1] * view.camera.scale() : 1.0;
  MarkList line;
  line.stroke({{10, 10}, {float(10 + 2 * step), 10}}, 1, Colour{}, 0);
  const std::string outline = warning(1, line);
  EXPECT_TRUE(has(outline, "swarm \"outline\": SilhouetteFollow drew only 2 particle spacings of outline for the")) << outline;
  EXPECT_TRUE(has(outline, "(a round surface of that many has about ")) << outline;
  EXPECT_TRUE(has(outline, "'min_jump_mm'")) << outline;
  line.stroke({{10, 20}, {float(10 + 0.02 * 2 * std::sqrt(M_PI * double(seen)) * step), 20}}, 1, Colour{}, 0);
  EXPECT_EQ(warning(1, line), "");
}

TEST(EmptyDrawing, ASceneThatDrawsSaysNothing) {
  // The default head scene: the filtering skin and the unfiltered bone seen
  // through it, both in Dots.
  test::HeadScene h;
  h.size = 48;
  h.step = "0.015";
  h.files = R"(["head.svg"])";
  Ran r = run(test::headSceneText(h));
  EXPECT_TRUE(warningsOf(r).empty()) << allOf(r.session->progress().warnings());
}

TEST(EmptyDrawing, HideDrawsNothingWithoutAWarning) {
  Ran r = run(test::headSceneText(smallHead({{"skin", "40", "", "true", 0, "type = \"Hide\"\n"},
                                             {"bone", "200", "#a02020", "false", 0, "type = \"Dots\"\n"}})));
  EXPECT_TRUE(warningsOf(r).empty()) << allOf(r.session->progress().warnings());
}

TEST(EmptyDrawing, ContoursOfASphereSayNothing) {
  for (const char* method : {"volume", "flies"}) {
    SCOPED_TRACE(method);
    Ran r = run(std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 48\n[camera]\nazimuth = 20\nelevation = 10\n"
                            "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 60\nheight_mm = 60\n"
                            "[[swarm]]\nname = \"ball\"\nfilter = true\n"
                            "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.015\n"
                            "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nmethod = \"") + method + "\"\n");
    EXPECT_TRUE(warningsOf(r).empty()) << allOf(r.session->progress().warnings());
  }
}

TEST(EmptyDrawing, RenderPrintsTheWarningOnStderrAndExitsZero) {
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/s.toml", test::headSceneText(litHead("type = \"StippleScaled\"\nthreshold = 0\n")));
  // Quiet silences progress, not warnings.
  const test::CliResult r = test::runCli("render --quiet --backend reference " + dir + "/s.toml --out " + dir + "/out");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "volumeflies: warning: swarm \"skin\": StippleScaled drew no mark")) << r.err;
  EXPECT_TRUE(has(r.err, "'threshold'")) << r.err;
  size_t lines = 0;
  for (char c : r.err) lines += c == '\n';
  EXPECT_EQ(lines, 1u) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/head.svg"));
}

// The regression: an oblique (20°), anisotropic (4 x 4 x 5 mm) scan of the
// phantom head, its skin as a label map (`volumeflies labels --min 41`), a
// smooth derived surface of it, and its outline drawn by SilhouetteFollow on
// a copy of the stippled swarm, as phantom-top-light-contours.toml does on
// a scan. The copy used to live on the first volume, the scan, whose 0.5
// normalised iso-surface (127.5) is not the skin: method = "flies" drew no
// mark (pieces reprojected onto a surface far from their flies), and
// method = "volume" drew the outline of that other surface. The copy of the
// raw scan's skin drew its outline all along.
TEST(EmptyDrawing, ACopyOfADerivedLabelSurfaceDrawsItsOutlineAsTheRawScanDoes) {
  const std::string dir = test::scratchDir();
  ScanPhantomGrid grid;
  grid.spacing = {4, 4, 5};
  grid.obliqueDegrees = 20;
  const VoxelData scan = makeScanPhantom(PhantomShape::Head, grid, 1, 2);
  writeVdb(scan, dir + "/head445.vdb");
  ComponentOptions opt;
  opt.lo = 41;
  opt.maxComponents = 1;
  writeLabelNrrd(labelComponents(scan, opt).labels, dir + "/skin.seg.nrrd", {});

  auto swarm = [](const std::string& name, const std::string& volume, const std::string& iso) {
    return "[[swarm]]\nname = \"" + name + "\"\nvolume = \"" + volume + "\"\nfilter = true\n"
           "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + iso + "\nstep = 0.008\n"
           "[swarm.visualiser]\ntype = \"StippleScaled\"\nthreshold = 0.9\n";
  };
  auto copy = [](const std::string& name, const std::string& of, const std::string& method) {
    return "[[swarm]]\nname = \"" + name + "\"\ncopy_of = \"" + of + "\"\nfilter = true\ndepth_test = false\n"
           "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nmethod = \"" + method + "\"\nthreshold = 0.3\n";
  };
  const std::string volumes = "seed = 1\n[[volume]]\nname = \"ct\"\nfile = \"" + dir + "/head445.vdb\"\n"
                              "[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + dir + "/skin.seg.nrrd\"\n"
                              "[[volume]]\nname = \"skin\"\nfrom = \"seg\"\nlabels = [1]\nsmooth = 1.0\n"
                              "[camera]\nazimuth = 35\nelevation = 15\n"
                              "[output]\nfiles = [\"h.svg\"]\nwidth_mm = 80\nheight_mm = 80\n";
  // [raw, derived][flies, volume]: the outline's strokes on the page (one
  // camera: both scenes frame the scan, their first volume).
  std::vector<std::vector<PagePoint>> outline[2][2];
  for (int derived = 0; derived < 2; ++derived) {
    const std::string vol = derived ? "skin" : "ct", iso = derived ? "\"0.5 normalised\"" : "41";
    Ran r = run(volumes + swarm("s", vol, iso) + copy("flies", "s", "flies") + copy("traced", "s", "volume"));
    EXPECT_EQ(r.scene.swarms[1].volumeIndex, r.scene.swarms[0].volumeIndex) << "a copy lives on its source's volume";
    const View view = sceneViews(r.scene, r.volumes).front();
    const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
    EXPECT_TRUE(r.session->progress().warnings().empty()) << (derived ? "derived: " : "raw: ")
                                                          << allOf(r.session->progress().warnings());
    outline[derived][0] = strokesOf(d, "flies");
    outline[derived][1] = strokesOf(d, "traced");
  }
  // The raw scan's per-fly outline is the reference: one line round the
  // head (the traced one doubles where the slice terraces show).
  const auto& ref = outline[0][0];
  ASSERT_GT(inkOf(ref), 200.0) << "the raw skin's outline, points";
  for (int m = 0; m < 2; ++m) {
    SCOPED_TRACE(m ? "method = volume" : "method = flies");
    // The derived skin is the same surface, smoother: about as much outline,
    // on the raw one. Before the fix, "flies" drew nothing and "volume" the
    // outline of the scan's 127.5 surface, 4 % of it within 2 pt of this.
    EXPECT_GT(inkOf(outline[1][m]), 0.5 * inkOf(ref));
    EXPECT_LT(inkOf(outline[1][m]), 2.0 * inkOf(ref));
    EXPECT_GT(fractionNear(outline[1][m], ref, 1.5), 0.8);
  }
}

TEST(EmptyDrawing, ACopyNamingAnotherVolumeNeedsAScript) {
  const std::string text = "seed = 1\n[[volume]]\nname = \"ct\"\nphantom = \"head\"\nsize = 32\n"
                           "[[volume]]\nname = \"tissues\"\nkind = \"labels\"\nphantom = \"head-labels\"\nsize = 32\n"
                           "[[volume]]\nname = \"brain\"\nfrom = \"tissues\"\nlabels = [\"brain\"]\n"
                           "[output]\nfiles = [\"c.svg\"]\n"
                           "[[swarm]]\nname = \"b\"\nvolume = \"brain\"\n"
                           "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = \"0.5 normalised\"\nstep = 0.02\n"
                           "[swarm.visualiser]\ntype = \"Dots\"\n"
                           "[[swarm]]\nname = \"c\"\ncopy_of = \"b\"\n"
                           "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\n";
  const Scene s = parseSceneText(text, "copy.toml", "");
  EXPECT_EQ(s.swarms[1].volumeIndex, 2) << "no 'volume': the source's";
  test::expectBadInput([&] { parseSceneText(test::replaceOnce(text, "copy_of = \"b\"\n", "copy_of = \"b\"\nvolume = \"ct\"\n"), "copy.toml", ""); },
                       {"copy.toml", "swarm \"c\"", "\"brain\"", "drop 'volume'"});
  // With a script of its own the copy may move to another volume.
  const Scene moved = parseSceneText(
      test::replaceOnce(text, "copy_of = \"b\"\n",
                        "copy_of = \"b\"\nvolume = \"ct\"\n[[swarm.script]]\ntype = \"FindIsoHillclimber\"\niso = 40\n"),
      "copy.toml", "");
  EXPECT_EQ(moved.swarms[1].volumeIndex, 0);
}
