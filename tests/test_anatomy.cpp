// Choosing the anatomy: several volumes on different grids in one patient
// frame, derived label surfaces, focus regions, clips and their outlines,
// per-swarm light and framing on the drawing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "anatomy_support.h"
#include "scene_support.h"
#include "styles/clip_outline.h"
#include "test_support.h"
#include "volume/label_distance.h"

namespace vf {
namespace {

const Vec3d kCentre(23.5, 23.5, 23.5);
constexpr double kRadius = 14.0;

std::string swarmText(const std::string& name, const std::string& volume, const std::string& iso,
                      const std::string& extra = "", int floaters = 0) {
  std::string s = "[[swarm]]\nname = \"" + name + "\"\nvolume = \"" + volume + "\"\nfilter = true\n" + extra +
                  "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + iso + "\nstep = 0.01\n";
  if (floaters) s += "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = " + std::to_string(floaters) + "\n";
  return s + "[swarm.visualiser]\ntype = \"Dots\"\n";
}

const char* kCameraAndOutput = "[camera]\nazimuth = 30\nelevation = 20\n[output]\nfiles = [\"x.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n";

// Distance (mm) of each fly from the analytic sphere.
std::vector<double> sphereErrors(const test::RanScene& r, size_t swarm, const Vec3d& c, double radius) {
  std::vector<double> e;
  for (const Vec3f& p : r.scene.swarms[swarm].swarm.position)
    e.push_back(std::abs((r.volume().windowToPatient(Vec3d(p)) - c).length() - radius));
  return e;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[size_t(q * double(v.size() - 1))];
}

TEST(Anatomy, VolumesOnDifferentGridsGiveTheSameSurface) {
  const std::string dir = test::scratchDir();
  const test::TestGrid a = test::TestGrid::centredOn(kCentre, {48, 48, 48}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  // Another size, spacing and an oblique direction.
  const test::TestGrid b = test::TestGrid::centredOn(kCentre + Vec3d(0.7, -0.4, 0.3), {40, 36, 34},
                                                     Vec3d(1.1, 1.2, 1.3), test::rotation(25, 15));
  auto field = [](const Vec3d& p) { return test::sphereField(p, kCentre, kRadius); };
  test::writeNrrd(dir + "/a.nhdr", a, "float", field);
  test::writeNrrd(dir + "/b.nhdr", b, "float", field);
  const std::string text = "seed = 1\n[[volume]]\nname = \"a\"\nfile = \"" + dir + "/a.nhdr\"\n[[volume]]\nname = \"b\"\nfile = \"" +
                           dir + "/b.nhdr\"\n" + kCameraAndOutput + swarmText("on_a", "a", "127.5") +
                           swarmText("on_b", "b", "127.5");
  const test::RanScene r = test::runSceneText(text);
  ASSERT_GT(r.scene.swarms[0].swarm.size(), 1000u);
  ASSERT_GT(r.scene.swarms[1].swarm.size(), 1000u);
  // The frame's voxel is 1 mm: errors in mm are errors in voxels.
  const auto ea = sphereErrors(r, 0, kCentre, kRadius), eb = sphereErrors(r, 1, kCentre, kRadius);
  EXPECT_LT(quantile(ea, 0.95), 0.05);
  EXPECT_LT(quantile(eb, 0.95), 0.05);
  // The two surfaces agree with each other too: mean radii within 0.05 voxel.
  double ma = 0, mb = 0;
  for (const Vec3f& p : r.scene.swarms[0].swarm.position) ma += (r.volume().windowToPatient(Vec3d(p)) - kCentre).length();
  for (const Vec3f& p : r.scene.swarms[1].swarm.position) mb += (r.volume().windowToPatient(Vec3d(p)) - kCentre).length();
  EXPECT_NEAR(ma / double(ea.size()), mb / double(eb.size()), 0.05);
  std::printf("sphere on the frame grid: p95 %.4f voxel; on the oblique grid, resampled: p95 %.4f; mean radii %.4f / %.4f\n",
              quantile(ea, 0.95), quantile(eb, 0.95), ma / double(ea.size()), mb / double(eb.size()));
}

// A 64³ label map: a sphere of label 1 (radius 20 voxels), a box of label 2.
std::string writeLabelSphere(const std::string& dir) {
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(31.5), {64, 64, 64}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  test::writeNrrd(dir + "/seg.nhdr", g, "uint8", [](const Vec3d& p) {
    if ((p - Vec3d(31.5)).length() <= 20.0) return 1.0;
    if (p[0] < 6 && p[1] < 6 && p[2] < 6) return 2.0;
    return 0.0;
  });
  return dir + "/seg.nhdr";
}

TEST(Anatomy, DerivedLabelSurfaceIsASmoothSphere) {
  const std::string file = writeLabelSphere(test::scratchDir());
  const std::string text = "seed = 1\n[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + file +
                           "\"\n[[volume]]\nname = \"ball\"\nfrom = \"seg\"\nlabels = [1]\nsmooth = 1\n" + kCameraAndOutput +
                           swarmText("ball", "ball", "\"0.5 normalised\"");
  const test::RanScene r = test::runSceneText(text);
  const Swarm& s = r.scene.swarms[0].swarm;
  ASSERT_GT(s.size(), 2000u);
  const auto e = sphereErrors(r, 0, Vec3d(31.5), 20.0);
  double signedMean = 0;
  for (const Vec3f& p : s.position) signedMean += (r.volume().windowToPatient(Vec3d(p)) - Vec3d(31.5)).length() - 20.0;
  EXPECT_LT(quantile(e, 0.95), 0.1) << "median " << quantile(e, 0.5) << " mean signed " << signedMean / double(s.size());
  // No terraces: the normals stay radial.
  std::vector<double> deg;
  for (size_t i = 0; i < s.size(); ++i) {
    Vec3d radial = r.volume().windowToPatient(Vec3d(s.position[i])) - Vec3d(31.5);
    radial.normalize();
    deg.push_back(std::acos(std::clamp(Vec3d(s.normal[i]).dot(radial), -1.0, 1.0)) * 180 / M_PI);
  }
  EXPECT_LT(quantile(deg, 0.95), 3.0);
  std::printf("label sphere r = 20, smooth = 1: distance p95 %.3f voxel (mean signed %.3f), normal p95 %.2f deg\n",
              quantile(e, 0.95), signedMean / double(s.size()), quantile(deg, 0.95));
}

TEST(Anatomy, RegionsKeepEveryFlyInside) {
  // The sphere phantom's surface, restricted to a box (after location and
  // 25 floater steps) and to the outside of a sphere.
  const std::string text = std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 48\n") + kCameraAndOutput +
                           swarmText("box", "main", "127.5", "", 25) +
                           "[swarm.region]\nbox = [[10, 0, 0], [47, 23.5, 47]]\n" +
                           swarmText("sphere", "main", "127.5", "", 25) +
                           "[swarm.region]\nsphere = { centre = [23.5, 7, 23.5], radius_mm = 12 }\ninside = false\n";
  test::RanScene r = test::runSceneText(text);
  ASSERT_TRUE(r.scene.swarms[0].domain && r.scene.swarms[1].domain);
  for (const auto& spec : r.scene.swarms) {
    ASSERT_GT(spec.swarm.size(), 500u) << spec.style.name;
    for (const Vec3f& p : spec.swarm.position) ASSERT_TRUE(spec.domain->contains(Vec3d(p))) << spec.style.name;
  }
  // Flies right up to the box's face: the region is filled, not eroded.
  double nearest = 1e9;
  for (const Vec3f& p : r.scene.swarms[0].swarm.position)
    nearest = std::min(nearest, std::abs(r.volume().windowToPatient(Vec3d(p))[1] - 23.5));
  EXPECT_LT(nearest, 1.0);
}

TEST(Anatomy, LabelRegionWithMarginFollowsTheLabels) {
  // The sphere phantom's surface (radius 0.35 of 47 mm ≈ 16.45 mm) inside
  // label 1 of a smaller label ball, grown by a margin.
  const std::string dir = test::scratchDir();
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(23.5), {48, 48, 48}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  test::writeNrrd(dir + "/seg.nhdr", g, "uint8", [](const Vec3d& p) { return p[2] > 30 ? 1.0 : 0.0; });
  const std::string text = std::string("seed = 1\n[[volume]]\nname = \"ct\"\nphantom = \"sphere\"\nsize = 48\n") +
                           "[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + dir + "/seg.nhdr\"\n" +
                           kCameraAndOutput + swarmText("cap", "ct", "127.5", "", 10) +
                           "[swarm.region]\nvolume = \"seg\"\nlabels = [1]\nmargin_mm = 2\n";
  test::RanScene r = test::runSceneText(text);
  const Swarm& s = r.scene.swarms[0].swarm;
  ASSERT_GT(s.size(), 200u);
  double lowest = 1e9;
  for (const Vec3f& p : s.position) lowest = std::min(lowest, r.volume().windowToPatient(Vec3d(p))[2]);
  // The labels start at z = 31 (boundary 30.5); two mm of margin: 28.5.
  EXPECT_GT(lowest, 28.5 - 0.3);
  EXPECT_LT(lowest, 28.5 + 0.6);
}

TEST(Anatomy, ClippedSwarmNeitherDrawsNorHidesOnTheRemovedSide) {
  // The skull of the small head under its skin; the clip removes the
  // anterior half (y < 32) of the skin only: the skull shows there.
  const std::string base = std::string("seed = 1\n[volume]\nphantom = \"head\"\nsize = 64\n") + kCameraAndOutput +
                           swarmText("skin", "main", "40") + swarmText("skull", "main", "200");
  const std::string clip = "[[clip]]\npoint = [0, 32, 0]\nnormal = [0, -1, 0]\nswarms = [\"skin\"]\noutline = true\n";
  test::RanScene plain = test::runSceneText(base);
  test::RanScene cut = test::runSceneText(base + clip);
  const View view = sceneViews(cut.scene, cut.volumes).front();
  const ViewVisibility seen = sceneVisibility(*cut.session, cut.scene, cut.volumes, view, 2);
  const ViewVisibility seenPlain = sceneVisibility(*plain.session, plain.scene, plain.volumes, view, 2);
  size_t skullSeen = 0, skullSeenPlain = 0;
  for (size_t i = 0; i < cut.scene.swarms[0].swarm.size(); ++i)
    if (seen.labels[0][i] == 1) EXPECT_GE(cut.volume().windowToPatient(Vec3d(cut.scene.swarms[0].swarm.position[i]))[1], 32.0);
  for (uint8_t l : seen.labels[1]) skullSeen += l == 1;
  for (uint8_t l : seenPlain.labels[1]) skullSeenPlain += l == 1;
  EXPECT_GT(skullSeen, skullSeenPlain * 3) << "the skull shows where the skin was cut away";
  // The outline: on the plane, on the skin's iso-surface.
  const Volume& v = cut.volume();
  const CutPlane plane{v.patientToWindow(Vec3d(0, 32, 0)), Vec3d(0, -1, 0)};
  const double iso = cut.scene.swarms[0].swarm.isoNormalised;
  const auto lines = cutOutline(v, iso, plane, [](const Vec3d&) { return true; });
  ASSERT_FALSE(lines.empty());
  const double voxel = v.meanVoxelInWindow();
  for (const auto& line : lines)
    for (const Vec3d& p : line) {
      ASSERT_LT(std::abs((p - plane.point).dot(plane.normal)), 0.5 * voxel);
      ASSERT_LT(std::abs(v.value(p) - iso) / (v.gradient(p).length() * voxel), 0.5);
    }
  const Drawing d = visualise(*cut.session, cut.scene, cut.volumes, view, seen);
  size_t strokes = 0;
  for (const Mark& m : test::layerMarks(d, 0)) strokes += m.kind == Mark::Kind::Stroke;
  EXPECT_GT(strokes, 0u) << "the outline is drawn in the skin's layer";
}

TEST(Anatomy, SwarmLightAndDrawingFrame) {
  // The box phantom's flies only in a thin slab: frame = "drawing" fills the page with it.
  const std::string slab = std::string("seed = 1\n[volume]\nphantom = \"box\"\nsize = 48\n") +
                           "[camera]\nazimuth = 0\nelevation = 0\nframe = \"drawing\"\n[output]\nfiles = [\"x.svg\"]\n"
                           "width_mm = 60\nheight_mm = 60\ndpi = 100\n" +
                           swarmText("slab", "main", "127.5") + "[swarm.region]\nbox = [[0, 0, 20], [47, 47, 27]]\n";
  test::RanScene r = test::runSceneText(slab);
  const View view = sceneViews(r.scene, r.volumes).front();
  double x0 = 1e9, x1 = -1e9;
  for (const Vec3f& p : r.scene.swarms[0].swarm.position) {
    const auto q = view.camera.project(Vec3d(p));
    x0 = std::min(x0, q.x);
    x1 = std::max(x1, q.x);
  }
  EXPECT_NEAR(x1 - x0, 0.98 * view.camera.pageWidth(), 1.0);
  EXPECT_NEAR(0.5 * (x0 + x1), 0.5 * view.camera.pageWidth(), 1.0);
  // [swarm.light]: the same flies lit from behind turn dark.
  std::string lit = std::string("seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 32\n") + kCameraAndOutput +
                    swarmText("front", "main", "127.5") +
                    swarmText("back", "main", "127.5", "") + "[swarm.light]\ndirections = [0, 0, -1]\n";
  // Unfiltered, so the two copies of one surface do not hide each other.
  lit = test::replaceOnce(test::replaceOnce(lit, "filter = true", "filter = false"), "filter = true", "filter = false");
  lit = test::replaceOnce(lit, "dpi = 100\n", "dpi = 100\ninterleave = false\n");
  test::RanScene l = test::runSceneText(test::replaceOnce(test::replaceOnce(lit, "type = \"Dots\"", "type = \"StippleDensity\""),
                                                          "type = \"Dots\"", "type = \"StippleDensity\""));
  const Drawing d = renderView(*l.session, l.scene, l.volumes, sceneViews(l.scene, l.volumes).front(), 2);
  // The same flies, one swarm lit from the eye, the other from behind: the
  // tone, so the stipples, differ.
  const double front = double(test::layerMarks(d, 0).size()), back = double(test::layerMarks(d, 1).size());
  EXPECT_GT(std::abs(front - back), 0.3 * std::max(front, back)) << front << " vs " << back;
}

TEST(Anatomy, SegNrrdNamesAndColoursReachTheScene) {
  const std::string dir = test::scratchDir();
  const std::string make = "python3 -S " + std::string(VF_SOURCE_DIR) + "/tests/make_label_files.py " + dir + " > /dev/null 2>&1";
  if (std::system(make.c_str()) != 0) GTEST_SKIP() << "python3 could not run tests/make_label_files.py";
  // 3D Slicer's segment metadata: the liver picked by name, its colour taken.
  const std::string text = "seed = 1\n[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + dir +
                           "/seg.seg.nrrd\"\n[[volume]]\nname = \"liver\"\nfrom = \"seg\"\nlabels = [\"Liver\"]\n" +
                           kCameraAndOutput + test::replaceOnce(swarmText("liver", "liver", "\"0.5 normalised\""), "filter = true\n",
                                                                "filter = true\ncolour = \"label\"\n");
  const test::RanScene r = test::runSceneText(text);
  EXPECT_GT(r.scene.swarms[0].swarm.size(), 100u);
  const Colour c = r.scene.swarms[0].style.colour;
  EXPECT_NEAR(c.r, 221 / 255.0, 0.005);
  EXPECT_NEAR(c.g, 130 / 255.0, 0.005);
  EXPECT_NEAR(c.b, 101 / 255.0, 0.005);
  // A NIfTI label map named by the colour table beside it; an unknown name lists the table's.
  test::expectBadInput([&] {
    test::runSceneText("seed = 1\n[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + dir + "/labels.nii\"\nlabels_file = \"" +
                           dir + "/labels.ctbl\"\n[[volume]]\nname = \"x\"\nfrom = \"seg\"\nlabels = [\"pancreas\"]\n" +
                           kCameraAndOutput + swarmText("x", "x", "0.5"), 2, Backend::Reference, "nii.toml");
  }, {"nii.toml", "no label named \"pancreas\"", "liver"});
}

TEST(Anatomy, BadInputNamesTheKey) {
  const std::string dir = test::scratchDir();
  const std::string seg = writeLabelSphere(dir);
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(500.0), {16, 16, 16}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  test::writeNrrd(dir + "/far.nhdr", g, "float", [](const Vec3d& p) { return 0.5 + 0.01 * p[0]; });
  const std::string head = "seed = 1\n[[volume]]\nname = \"seg\"\nkind = \"labels\"\nfile = \"" + seg + "\"\n";
  auto run = [&](const std::string& text) { test::runSceneText(text, 2, Backend::Reference, "bad.toml"); };
  auto parse = [&](const std::string& text) { parseSceneText(text, "bad.toml", ""); };
  // Labels on a float volume.
  test::expectBadInput([&] { run("seed = 1\n[[volume]]\nname = \"x\"\nkind = \"labels\"\nfile = \"" + dir + "/far.nhdr\"\n" +
                                 kCameraAndOutput + swarmText("s", "x", "0.5")); },
                       {"bad.toml:5", "far.nhdr", "kind = \"labels\""});
  // An unknown label name lists the known ones.
  test::expectBadInput([&] { run("seed = 1\n[[volume]]\nname = \"t\"\nkind = \"labels\"\nphantom = \"head-labels\"\nsize = 32\n"
                                 "[[volume]]\nname = \"b\"\nfrom = \"t\"\nlabels = [\"brian\"]\n" +
                                 std::string(kCameraAndOutput) + swarmText("s", "b", "\"0.5 normalised\"")); },
                       {"bad.toml", "brian", "skin, brain, vessels, bone"});
  // A region naming a missing volume.
  test::expectBadInput([&] { parse(head + kCameraAndOutput + swarmText("s", "seg", "0.5") + "[swarm.region]\nvolume = \"organs\"\nlabels = [1]\n"); },
                       {"bad.toml", "region", "organs", "known: seg"});
  // Volumes that do not overlap.
  test::expectBadInput([&] { run(head + "[[volume]]\nname = \"far\"\nfile = \"" + dir + "/far.nhdr\"\n" + kCameraAndOutput +
                                 swarmText("s", "seg", "0.5")); },
                       {"bad.toml:8", "\"far\" does not overlap volume \"seg\""});
  // A clip normal of length 0.
  test::expectBadInput([&] { parse(head + kCameraAndOutput + swarmText("s", "seg", "0.5") + "[[clip]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n"); },
                       {"bad.toml", "clip 1", "non-zero length"});
  // A negative smooth.
  test::expectBadInput([&] { parse(head + "[[volume]]\nname = \"d\"\nfrom = \"seg\"\nlabels = [1]\nsmooth = -1\n" + kCameraAndOutput +
                                   swarmText("s", "d", "0.5")); },
                       {"bad.toml:10", "'smooth'"});
  // A swarm naming no volume.
  test::expectBadInput([&] { parse(head + kCameraAndOutput + swarmText("s", "ct", "0.5")); }, {"bad.toml", "no volume is named \"ct\""});
}

}  // namespace
}  // namespace vf
