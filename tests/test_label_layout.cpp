// Label layout and anchors (issue 33): six labels round the phantom head,
// framed on the drawing, go in columns beside it: no text over another or
// over the drawing's ink, no leader crossing another, all inside the
// printable box; each anchor is a fly seen in the view within snap_mm of its
// `at`; a label with nothing seen near it is reported once and not drawn
// unless leader = false.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "output/writer.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "styles/annotations.h"
#include "test_support.h"

using namespace vf;

namespace {

struct Figure {
  test::RanScene ran;
  std::optional<View> view;
  ViewVisibility seen;
  Drawing d;
};

constexpr double kMm = 72.0 / 25.4;

// The head with frame = "drawing"; `labels` picks the labels from the run
// (the flies are known only then) before the view is framed and drawn.
void draw(Figure& f, const std::function<void(Figure&)>& labels) {
  test::HeadScene h;
  h.files = R"(["head.svg"])";
  h.extra = "[annotations]\nfont_pt = 7\n";
  std::string text = test::replaceOnce(test::headSceneText(h), "[camera]\n", "[camera]\nframe = \"drawing\"\n");
  f.ran = test::runSceneText(text, 2, Backend::Reference, "layout.toml");
  labels(f);
  f.view = sceneViews(f.ran.scene, f.ran.volumes).front();
  f.seen = sceneVisibility(*f.ran.session, f.ran.scene, f.ran.volumes, *f.view, 2);
  f.d = visualise(*f.ran.session, f.ran.scene, f.ran.volumes, *f.view, f.seen);
}

// Six labels round the skin's silhouette: the fly farthest out in six
// directions of the page, its `at` moved 6 mm inside the head (as a point
// picked in a viewer under the surface would be).
void sixRound(Figure& f) {
  const Volume& v = f.ran.volume();
  const View view = sceneViews(f.ran.scene, f.ran.volumes).front();
  const Swarm& skin = f.ran.scene.swarms[0].swarm;
  const Vec3d centre = v.patientToWindow(Vec3d(31.5, 31.5, 31.5));
  const Camera::Projected c = view.camera.project(centre);
  const char* names[] = {"landmark 1", "landmark 2", "landmark 3", "landmark 4", "landmark 5", "landmark six"};
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / 6;
    double best = -1e300;
    Vec3d pick;
    for (size_t i = 0; i < skin.size(); ++i) {
      const Vec3d p(skin.position[i]);
      if (Vec3d(skin.normal[i]).dot(view.camera.toEye(p)) < 0.3) continue;
      const Camera::Projected q = view.camera.project(p);
      const double s = (q.x - c.x) * std::cos(a) + (q.y - c.y) * std::sin(a);
      if (s > best) best = s, pick = p;
    }
    AnnotationSettings::Label l;
    l.text = names[k];
    const Vec3d pp = v.windowToPatient(pick), cc(31.5, 31.5, 31.5);
    l.at = pp + (cc - pp) * (6.0 / (cc - pp).length());
    l.location = "layout.toml:" + std::to_string(20 + k);
    f.ran.scene.annotations.labels.push_back(l);
  }
}

struct Seg {
  double x0, y0, x1, y1;
};

bool cross(const Seg& a, const Seg& b) {
  auto side = [](double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
  };
  const double d1 = side(b.x0, b.y0, b.x1, b.y1, a.x0, a.y0), d2 = side(b.x0, b.y0, b.x1, b.y1, a.x1, a.y1);
  const double d3 = side(a.x0, a.y0, a.x1, a.y1, b.x0, b.y0), d4 = side(a.x0, a.y0, a.x1, a.y1, b.x1, b.y1);
  return d1 * d2 < 0 && d3 * d4 < 0;
}

const AnnotationGroup* group(const Drawing& d, const std::string& text) {
  for (const AnnotationGroup& g : d.annotations)
    if (!g.texts.empty() && g.texts[0].text == text) return &g;
  return nullptr;
}

}  // namespace

TEST(LabelLayout, SixLabelsRoundTheHeadNeitherOverlapNorCrossNorCoverInk) {
  Figure f;
  draw(f, sixRound);
  const Drawing& d = f.d;
  if (const char* out = std::getenv("VF_LABEL_LAYOUT_PNG")) writeDrawing(d, out);  // to look at it
  // The drawing's ink at 1 pt cells, grown by one cell.
  const int W = int(std::ceil(d.width)) + 2, H = int(std::ceil(d.height)) + 2;
  std::vector<uint8_t> ink(size_t(W) * H, 0), grown(ink.size(), 0);
  auto paint = [&](double x, double y, double r) {
    for (int j = int(std::floor(y - r)); j <= int(std::ceil(y + r)); ++j)
      for (int i = int(std::floor(x - r)); i <= int(std::ceil(x + r)); ++i)
        if (i >= 0 && j >= 0 && i < W && j < H && std::hypot(i + 0.5 - x, j + 0.5 - y) <= r + 0.71)
          ink[size_t(j) * W + i] = 1;
  };
  for (const Mark& m : d.marks.marks)
    for (uint32_t k = 0; k < m.count; ++k) {
      const PagePoint& p = d.marks.point(m, k);
      if (m.kind == Mark::Kind::Dot || k == 0) {
        paint(p[0], p[1], m.kind == Mark::Kind::Dot ? m.size : 0.5 * m.size);
        continue;
      }
      const PagePoint& q = d.marks.point(m, k - 1);
      const int n = int(std::ceil(std::hypot(p[0] - q[0], p[1] - q[1]) / 0.5)) + 1;
      for (int s = 0; s <= n; ++s)
        paint(q[0] + (p[0] - q[0]) * s / n, q[1] + (p[1] - q[1]) * s / n, 0.5 * m.size);
    }
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          if (i + di >= 0 && j + dj >= 0 && i + di < W && j + dj < H && ink[size_t(j + dj) * W + i + di])
            grown[size_t(j) * W + i] = 1;
  std::vector<std::array<double, 4>> boxes;
  std::vector<Seg> leaders;
  for (const AnnotationGroup& g : d.annotations) {
    if (g.id.rfind("label-", 0) != 0) continue;
    ASSERT_EQ(g.texts.size(), 1u);
    boxes.push_back(annotationTextBox(g.texts[0]));
    for (const Mark& m : g.marks.marks)
      if (m.kind == Mark::Kind::Stroke) {
        const PagePoint &a = g.marks.point(m, 0), &b = g.marks.point(m, 1);
        leaders.push_back({a[0], a[1], b[0], b[1]});
      }
  }
  ASSERT_EQ(boxes.size(), 6u);
  EXPECT_EQ(leaders.size(), 6u) << "every anchor found";
  int overlaps = 0, crossings = 0, overInk = 0, outside = 0, leftCol = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const auto& b = boxes[i];
    leftCol += b[2] < 0.5 * d.width;
    for (size_t j = i + 1; j < boxes.size(); ++j) {
      const auto& c = boxes[j];
      overlaps += b[0] < c[2] && c[0] < b[2] && b[1] < c[3] && c[1] < b[3];
    }
    int cells = 0;
    for (int y = int(std::floor(b[1])); y < int(std::ceil(b[3])); ++y)
      for (int x = int(std::floor(b[0])); x < int(std::ceil(b[2])); ++x)
        cells += x >= 0 && y >= 0 && x < W && y < H && grown[size_t(y) * W + x];
    overInk += cells > 0;
    outside += b[0] < d.clip.x || b[1] < d.clip.y || b[2] > d.clip.x + d.clip.width || b[3] > d.clip.y + d.clip.height;
  }
  for (size_t i = 0; i < leaders.size(); ++i)
    for (size_t j = i + 1; j < leaders.size(); ++j) crossings += cross(leaders[i], leaders[j]);
  std::printf("6 labels: %d in the left column; %d text overlaps, %d leader crossings, %d over ink, %d outside\n",
              leftCol, overlaps, crossings, overInk, outside);
  EXPECT_EQ(overlaps, 0);
  EXPECT_EQ(crossings, 0);
  EXPECT_EQ(overInk, 0);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(leftCol, 0);
  EXPECT_LT(leftCol, 6);
  EXPECT_TRUE(f.ran.session->progress().warnings().empty());
  // frame = "drawing" left room: the drawing's ink spans less than the
  // printable width (the columns are beside it, not clamped over it).
  int x0 = W, x1 = 0;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      if (ink[size_t(j) * W + i]) x0 = std::min(x0, i), x1 = std::max(x1, i);
  EXPECT_LT(x1 - x0, 0.85 * d.clip.width);
}

TEST(LabelLayout, AnchorsSnapToAFlySeenWithinSnapMm) {
  Figure f;
  draw(f, [](Figure& f) {
    sixRound(f);
    f.ran.scene.annotations.labels.resize(2);
    f.ran.scene.annotations.labels[0].on = "skin";
    f.ran.scene.annotations.labels[1].on = "skin";
  });
  const Volume& v = f.ran.volume();
  const Swarm& skin = f.ran.scene.swarms[0].swarm;
  for (const auto& l : f.ran.scene.annotations.labels) {
    const AnnotationGroup* g = group(f.d, l.text);
    ASSERT_TRUE(g) << l.text;
    const Mark* dot = nullptr;
    for (const Mark& m : g->marks.marks)
      if (m.kind == Mark::Kind::Dot) dot = &m;
    ASSERT_TRUE(dot) << l.text;
    const PagePoint& a = g->marks.point(*dot, 0);
    // The anchor is where a seen skin fly within snap_mm of `at` projects.
    double bestPage = 1e300, bestMm = 0;
    for (size_t i = 0; i < skin.size(); ++i) {
      if (f.seen.labels[0][i] != 1) continue;
      const Camera::Projected q = f.view->camera.project(Vec3d(skin.position[i]));
      const double e = std::hypot(q.x + f.d.clip.x - a[0], q.y + f.d.clip.y - a[1]);
      if (e < bestPage) bestPage = e, bestMm = (v.windowToPatient(Vec3d(skin.position[i])) - l.at).length();
    }
    std::printf("%s: anchor %.4f pt from a seen skin fly %.2f mm from at\n", l.text.c_str(), bestPage, bestMm);
    EXPECT_LT(bestPage, 0.01);
    EXPECT_LE(bestMm, l.snapMm);
  }
}

TEST(LabelLayout, AnUnplaceableLabelIsReportedOnceAndDrawnOnlyWithoutALeader) {
  Figure f;
  draw(f, [](Figure& f) {
    sixRound(f);
    auto& ls = f.ran.scene.annotations.labels;
    ls.resize(1);
    AnnotationSettings::Label far = ls[0];
    far.text = "nowhere";
    far.at = Vec3d(31.5, 31.5, 400);
    far.location = "layout.toml:40";
    ls.push_back(far);
    far.text = "free text";
    far.leader = false;
    far.location = "layout.toml:44";
    ls.push_back(far);
  });
  const auto& warnings = f.ran.session->progress().warnings();
  int nowhere = 0, free = 0;
  for (const std::string& w : warnings) {
    std::printf("warning: %s\n", w.c_str());
    EXPECT_EQ(w.find('\n'), std::string::npos);
    nowhere += w.find("\"nowhere\"") != std::string::npos;
    free += w.find("\"free text\"") != std::string::npos;
  }
  EXPECT_EQ(nowhere, 1);
  EXPECT_EQ(free, 1);
  EXPECT_FALSE(group(f.d, "nowhere")) << "not drawn: it asks for a leader";
  const AnnotationGroup* g = group(f.d, "free text");
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->marks.marks.empty()) << "no leader";
  EXPECT_TRUE(group(f.d, "landmark 1"));
}

TEST(LabelLayout, OnNamingNoSwarmIsRefusedAndKeysParse) {
  test::expectBadInput(
      [] {
        Figure f;
        draw(f, [](Figure& f) {
          sixRound(f);
          f.ran.scene.annotations.labels[0].on = "liver";
        });
      },
      {"layout.toml:20", "liver", "no swarm"});
  test::HeadScene h;
  h.extra = "[annotations]\n[[annotations.label]]\ntext = \"x\"\nat = [1, 2, 3]\non = \"skin\"\nsnap_mm = 5\n"
            "leader = false\nposition = [10, 20]\n";
  const Scene s = parseSceneText(test::headSceneText(h), "a.toml", "");
  ASSERT_EQ(s.annotations.labels.size(), 1u);
  const auto& l = s.annotations.labels[0];
  EXPECT_EQ(l.on, "skin");
  EXPECT_EQ(l.snapMm, 5.0);
  EXPECT_FALSE(l.leader);
  EXPECT_TRUE(l.hasPosition);
  EXPECT_EQ(l.position[0], 10.0);
  EXPECT_EQ(l.position[1], 20.0);
  h.extra = "[annotations]\n[[annotations.label]]\ntext = \"x\"\nat = [1, 2, 3]\nposition = [10]\n";
  test::expectBadInput([&] { parseSceneText(test::headSceneText(h), "a.toml", ""); }, {"a.toml:", "position"});
}
