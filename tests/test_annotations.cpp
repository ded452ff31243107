// Annotations (issue 22 §4): the scale bar's printed length is length_mm of
// patient space at the view's scale, text stays editable <text> in its own
// Inkscape layer, the legend names every swarm, and a label's leader goes
// to its point unless a surface hides it.
#include <gtest/gtest.h>

#include <pugixml.hpp>

#include <cmath>
#include <cstdio>

#include "output/writer.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

// The sphere phantom (radius 0.35 of 64 voxels of 1 mm: 22.05 mm) seen from
// the front (−y), filtered, with a scale bar and two labels: one on the
// front of the sphere, one on its back.
std::string scene(const std::string& annotations) {
  return "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 0\nelevation = 0\n"
         "[output]\nfiles = [\"a.svg\"]\nwidth_mm = 80\nheight_mm = 80\n"
         "[[swarm]]\nname = \"ball\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n"
         "step = 0.02\n[swarm.visualiser]\ntype = \"Dots\"\n[annotations]\n" + annotations;
}

struct Written {
  test::RanScene ran;
  Drawing drawing;
  pugi::xml_document svg;
};

void render(const std::string& text, Written& w) {
  w.ran = test::runSceneText(text, 2, Backend::Reference, "ann.toml");
  w.drawing = renderView(*w.ran.session, w.ran.scene, w.ran.volumes, sceneViews(w.ran.scene, w.ran.volumes).front(), 2);
  const std::string dir = test::scratchDir();
  writeDrawing(w.drawing, dir + "/a.svg");
  writeDrawing(w.drawing, dir + "/a.pdf");
  writeDrawing(w.drawing, dir + "/a.png");
  ASSERT_TRUE(w.svg.load_file((dir + "/a.svg").c_str()));
}

pugi::xml_node byId(const pugi::xml_document& doc, const char* id) {
  return doc.find_node([&](const pugi::xml_node& n) { return std::string(n.attribute("id").value()) == id; });
}

}  // namespace

TEST(Annotations, TheScaleBarIsItsLengthOfPatientSpaceOnThePage) {
  Written w;
  render(scene("scale_bar = { length_mm = 20, position = \"bottom-right\" }\n"), w);
  const pugi::xml_node bar = byId(w.svg, "scale-bar");
  ASSERT_TRUE(bar);
  ASSERT_EQ(std::distance(bar.children("path").begin(), bar.children("path").end()), 1) << "one path: the bar";
  double x0, y0, x1, y1;
  ASSERT_EQ(std::sscanf(bar.child("path").attribute("d").value(), "M%lf %lfL%lf %lf", &x0, &y0, &x1, &y1), 4);
  // 20 patient mm across the view, projected: the page length it must have.
  const View view = sceneViews(w.ran.scene, w.ran.volumes).front();
  const Volume& v = w.ran.volume();
  const Vec3d a = v.patientToWindow(Vec3d(10, 20, 30));
  const Vec3d b = a + view.camera.right() * (20.0 / v.windowLength());
  ASSERT_NEAR((v.windowToPatient(b) - v.windowToPatient(a)).length(), 20.0, 1e-9);
  const auto pa = view.camera.project(a), pb = view.camera.project(b);
  const double want = std::hypot(pb.x - pa.x, pb.y - pa.y);
  std::printf("scale bar: %.4f pt on the page for 20 mm, projection gives %.4f pt\n", std::abs(x1 - x0), want);
  EXPECT_NEAR(std::abs(x1 - x0) / want, 1.0, 0.001);
  EXPECT_EQ(y0, y1);
  EXPECT_GT(x0, 40.0 * 72 / 25.4) << "bottom-right";
  EXPECT_STREQ(bar.child("text").text().get(), "20 mm");
  EXPECT_STREQ(bar.child("text").attribute("font-family").value(), kAnnotationFont);
  const pugi::xml_node layer = byId(w.svg, "annotations");
  EXPECT_STREQ(layer.attribute("inkscape:groupmode").value(), "layer");
  EXPECT_STREQ(layer.attribute("inkscape:label").value(), "annotations");
}

TEST(Annotations, LegendAndLabelsWithLeadersOnlyToSeenPoints) {
  Written w;
  // The sphere's centre is (31.5, 31.5, 31.5) mm in the phantom's frame;
  // from the front (−y) its front pole is seen, its back pole hidden.
  render(scene("legend = true\n[[annotations.label]]\ntext = \"front\"\nat = [31.5, 9.5, 31.5]\n"
               "[[annotations.label]]\ntext = \"back\"\nat = [31.5, 53.5, 31.5]\nleader = false\n"),
         w);
  const pugi::xml_node legend = byId(w.svg, "legend");
  ASSERT_TRUE(legend);
  EXPECT_STREQ(legend.child("text").text().get(), "ball");
  const pugi::xml_node front = byId(w.svg, "label-1"), back = byId(w.svg, "label-2");
  ASSERT_TRUE(front && back);
  EXPECT_STREQ(front.child("text").text().get(), "front");
  EXPECT_TRUE(front.child("path")) << "a leader to the seen point";
  EXPECT_FALSE(back.child("path")) << "no leader to a hidden point";
  // Placed outside the drawing's marks.
  float left = 1e9f, right = -1e9f;
  for (const auto& m : w.drawing.marks.marks) {
    left = std::min(left, w.drawing.marks.point(m)[0]);
    right = std::max(right, w.drawing.marks.point(m)[0]);
  }
  const double x = front.child("text").attribute("x").as_double();
  EXPECT_TRUE(x < left || x > right) << x;
}

TEST(Annotations, BadKeysNameTheFileAndLine) {
  test::expectBadInput([] { parseSceneText(scene("scale_bar = { length_mm = 20, position = \"middle\" }\n"), "a.toml", ""); },
                       {"a.toml:", "scale_bar", "bottom-left"});
  test::expectBadInput([] { parseSceneText(scene("[[annotations.label]]\ntext = \"x\"\n"), "a.toml", ""); },
                       {"a.toml:", "at"});
  test::expectBadInput([] { parseSceneText(scene("legend = 3\n"), "a.toml", ""); }, {"a.toml:", "legend"});
  // Too long for the page: said when drawn.
  Written w;
  test::expectBadInput([&] { render(scene("scale_bar = { length_mm = 500 }\n"), w); }, {"ann.toml:", "scale_bar", "500 mm", "shorter"});
}
