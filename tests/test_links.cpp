// Hatching by linking (thesis 5.3.3): linking never shares a fly and keeps
// hatch lengths within [min, max]; on a flat hexagonal lattice it follows a
// lattice direction exactly and zig-zags across the others, where the error
// correction of eqs. 5.15-5.16 keeps the mean direction on the preferred
// one; on the cylinder the links run along the axis; each of the five
// redistribution rules of figure 5.18 moves a three-fly configuration the
// way the thesis defines; the behaviours and the visualiser give the same
// result for any thread count and refuse missing inputs.
#include <gtest/gtest.h>

#include <toml++/toml.h>

#include <cmath>
#include <numeric>

#include "behaviours/behaviour.h"
#include "surface/hatch_links.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;
using namespace vf::linking;

namespace {

// A flat hexagonal lattice in the plane z = 0.5, rows along x, spacing a.
struct Lattice {
  std::vector<Vec3f> pos, normal;
};
Lattice hexLattice(int nx, int ny, double a) {
  Lattice l;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      l.pos.emplace_back(float(0.1 + a * (i + 0.5 * (j & 1))), float(0.1 + a * std::sqrt(3.0) / 2 * j), 0.5f);
      l.normal.emplace_back(0.0f, 0.0f, 1.0f);
    }
  return l;
}

std::vector<uint32_t> indexOrder(size_t n) {
  std::vector<uint32_t> o(n);
  std::iota(o.begin(), o.end(), 0u);
  return o;
}

// Hatches as lists of fly indices, from their starts.
std::vector<std::vector<int32_t>> hatches(const std::vector<LinkPair>& link) {
  std::vector<std::vector<int32_t>> out;
  for (size_t i = 0; i < link.size(); ++i) {
    if (link[i][0] >= 0 || link[i][1] < 0) continue;
    out.emplace_back();
    for (int32_t k = int32_t(i); k >= 0 && out.back().size() <= link.size(); k = link[size_t(k)][1]) out.back().push_back(k);
  }
  return out;
}

LinkSettings flatSettings(const Vec3d& dir, double a) {
  LinkSettings s;
  s.direction.preferred = dir.unit();
  s.radius = 1.6 * a;
  s.minLength = 3;
  s.maxLength = 8;
  return s;
}

std::vector<LinkPair> linkFlat(const Lattice& l, const LinkSettings& s) {
  CellGrid grid;
  grid.build(l.pos, float(s.radius), 1);
  std::vector<LinkPair> link;
  linkHatches(s, l.pos, l.normal, nullptr, nullptr, grid, indexOrder(l.pos.size()), link);
  return link;
}

using Ran = test::RanScene;

std::string cylinderScene(const std::string& extraScript, const std::string& visualiser = "type = \"Links\"",
                          bool filter = false, const std::string& direction = "[0, 0, 1]") {
  return std::string("seed = 4\n[volume]\nphantom = \"cylinder\"\nsize = 48\n[camera]\nazimuth = 0\nelevation = 0\n"
                     "[output]\nfiles = [\"c.svg\"]\nwidth_mm = 50\nheight_mm = 50\ndpi = 100\n"
                     "[[swarm]]\nname = \"tube\"\nfilter = ") +
         (filter ? "true" : "false") +
         "\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.025\n"
         "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 10\nbackend = \"reference\"\n"
         "[[swarm.script]]\ntype = \"LinkHatches\"\nradius = 0.04\ndirection = " + direction + "\nmin_length = 3\nmax_length = 12\n" +
         extraScript + "[swarm.visualiser]\n" + visualiser + "\n";
}

// Mean |cos| between the links and the window z axis, over links away from
// the cylinder's open ends.
double axisAlignment(const Swarm& s, size_t* count = nullptr) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const int32_t k = s.link[i][1];
    if (k < 0) continue;
    const Vec3d r = Vec3d(s.position[size_t(k)]) - Vec3d(s.position[i]);
    if (s.position[i].z() < 0.1f || s.position[i].z() > 0.9f) continue;
    sum += std::abs(r.unit().z());
    ++n;
  }
  if (count) *count = n;
  return n ? sum / double(n) : 0.0;
}

// Mean turning angle (degrees) between consecutive links.
double meanTurn(const Swarm& s) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const int32_t j = s.link[i][0], k = s.link[i][1];
    if (j < 0 || k < 0) continue;
    const Vec3d a = (Vec3d(s.position[i]) - Vec3d(s.position[size_t(j)])).unit();
    const Vec3d b = (Vec3d(s.position[size_t(k)]) - Vec3d(s.position[i])).unit();
    sum += std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
    ++n;
  }
  return n ? sum / double(n) : 0.0;
}

}  // namespace

TEST(Links, LinkingNeverSharesAFlyAndKeepsLengthsWithinBounds) {
  const double a = 0.02;
  const Lattice l = hexLattice(20, 20, a);
  for (const Vec3d dir : {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 0.4, 0)}) {
    const LinkSettings s = flatSettings(dir, a);
    const auto link = linkFlat(l, s);
    std::string why;
    EXPECT_TRUE(linksAreChains(link, &why)) << why;
    const auto hs = hatches(link);
    EXPECT_GT(hs.size(), 20u);
    size_t members = 0;
    for (const auto& h : hs) {
      EXPECT_GE(int(h.size()) - 1, s.minLength);
      EXPECT_LE(int(h.size()) - 1, s.maxLength);
      members += h.size();
    }
    size_t linked = 0;
    for (const auto& p : link) linked += p[0] >= 0 || p[1] >= 0;
    EXPECT_EQ(members, linked) << "every linked fly lies on exactly one hatch";
  }
}

TEST(Links, ALatticeDirectionIsFollowedExactly) {
  const double a = 0.02;
  const Lattice l = hexLattice(30, 12, a);
  const auto link = linkFlat(l, flatSettings(Vec3d(1, 0, 0), a));
  size_t links = 0;
  for (size_t i = 0; i < link.size(); ++i) {
    if (link[i][1] < 0) continue;
    const Vec3d r = Vec3d(l.pos[size_t(link[i][1])]) - Vec3d(l.pos[i]);
    EXPECT_NEAR(r.unit().x(), 1.0, 1e-5) << "along a row";
    EXPECT_NEAR(r.length(), a, 1e-5) << "to the immediate neighbour";
    ++links;
  }
  EXPECT_GT(links, 250u);
}

TEST(Links, ErrorCorrectionKeepsZigZagHatchesOnTheirDirection) {
  // A direction 20° from the x rows (and 40° from the 60° lattice
  // direction): no link can follow it. Without correction every link takes
  // the nearest lattice direction and the hatch runs 20° off; compensating
  // eqs. 5.15-5.16 mix in 60° links so the zig-zag averages out along d
  // (figure 5.17); with the signs as printed the correction repeats the
  // error and helps nothing.
  const double a = 0.02;
  const Lattice l = hexLattice(40, 40, a);
  const double angle = 20.0 * M_PI / 180.0;
  const Vec3d dir(std::cos(angle), std::sin(angle), 0);
  const ErrorCorrection modes[3] = {ErrorCorrection::Off, ErrorCorrection::Compensate, ErrorCorrection::Literal};
  double endToEnd[3] = {0, 0, 0}, turns[3] = {0, 0, 0};
  for (int m = 0; m < 3; ++m) {
    LinkSettings s = flatSettings(dir, a);
    s.errorCorrection = modes[m];
    s.minLength = 8;
    s.maxLength = 12;
    const auto link = linkFlat(l, s);
    const auto hs = hatches(link);
    ASSERT_GT(hs.size(), 10u);
    double sum = 0, turn = 0;
    size_t nt = 0;
    for (const auto& h : hs) {
      sum += std::acos(std::abs((Vec3d(l.pos[size_t(h.back())]) - Vec3d(l.pos[size_t(h.front())])).unit().dot(dir))) *
             180 / M_PI;
      for (size_t k = 1; k + 1 < h.size(); ++k) {
        const Vec3d u = (Vec3d(l.pos[size_t(h[k])]) - Vec3d(l.pos[size_t(h[k - 1])])).unit();
        const Vec3d v = (Vec3d(l.pos[size_t(h[k + 1])]) - Vec3d(l.pos[size_t(h[k])])).unit();
        turn += u.dot(v) < 0.99 ? 1.0 : 0.0;
        ++nt;
      }
    }
    endToEnd[m] = sum / double(hs.size());
    turns[m] = nt ? turn / double(nt) : 0.0;
  }
  std::printf("hatch end-to-end angle to d (20° off a lattice row): off %.1f°, compensate %.1f°, literal %.1f°; "
              "fraction of flies where the hatch turns: %.2f, %.2f, %.2f\n",
              endToEnd[0], endToEnd[1], endToEnd[2], turns[0], turns[1], turns[2]);
  EXPECT_NEAR(endToEnd[0], 20.0, 2.0) << "uncorrected: straight along the x rows";
  EXPECT_LT(endToEnd[1], 8.0) << "compensated: the zig-zag follows d on average";
  EXPECT_GT(turns[1], 0.2) << "... by zig-zagging (figure 5.17)";
  EXPECT_GT(endToEnd[2], 15.0) << "as printed: no better than uncorrected";
}

TEST(Links, OnACylinderLinksRunAlongTheAxis) {
  Ran r = test::runSceneText(cylinderScene(""), 2, Backend::Reference, "links.toml");
  const Swarm& s = r.scene.swarms[0].swarm;
  std::string why;
  ASSERT_TRUE(linksAreChains(s.link.values, &why)) << why;
  size_t n = 0;
  const double align = axisAlignment(s, &n);
  const auto st = measureLinks(DirectionSource{false, Vec3d(0, 0, 1)}, s.position, s.normal, nullptr, nullptr,
                               s.link.values);
  std::printf("cylinder: %zu flies, %zu hatches, %.2f links each, mean |cos(link, axis)| %.3f over %zu links\n",
              s.size(), st.hatches, st.meanLinks, align, n);
  EXPECT_GT(n, 500u);
  EXPECT_GT(align, 0.85);
  for (const auto& h : hatches(s.link.values)) {
    EXPECT_GE(h.size(), 4u);
    EXPECT_LE(h.size(), 13u);
  }
}

// ---- The five rules of figure 5.18 on three flies.

TEST(LinkRules, StraighteningMovesTheMiddleFlyOntoTheLineOfItsNeighbours) {
  const Vec3d prev(0, 0, 0), next(2, 0, 0), pi(1, 0.5, 0);
  const Vec3d f = straighteningForce(pi, prev, next);
  EXPECT_NEAR((f - Vec3d(0, -0.5, 0)).length(), 0.0, 1e-12) << "½(prev + next) − p";
  EXPECT_NEAR((pi + f).y(), 0.0, 1e-12);
}

TEST(LinkRules, AlignmentPullsTowardsTheFieldLineOfThePreviousFly) {
  // prev at the origin with field along x; p_i off at 45°: the force moves
  // it onto the x axis at the same distance.
  const Vec3d prev(0, 0, 0), d(1, 0, 0), pi(1, 1, 0);
  const Vec3d q = pi + alignmentForce(pi, prev, d);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  EXPECT_NEAR(q.x(), std::sqrt(2.0), 1e-12) << "d_j|r_ji|: the link keeps its length";
  EXPECT_NEAR(alignmentForce(Vec3d(2, 0, 0), prev, d).length(), 0.0, 1e-12) << "aligned: no force";
}

TEST(LinkRules, FoldPreventionUnfoldsAFoldedTriple) {
  // p_k → p_j → p_i folded back: p_i lies beside p_k.
  const Vec3d pk(0, 0, 0), pj(1, 0, 0), pi(0.1, 0.2, 0);
  const Vec3d f = foldForce(pi, pj, pk);
  EXPECT_GT(f.x(), 1.0) << "pushed out past p_j, away from the fold";
  const Vec3d q = pi + f;
  const double before = (pi - pj).unit().dot((pj - pk).unit()), after = (q - pj).unit().dot((pj - pk).unit());
  EXPECT_LT(before, 0.0) << "folded";
  EXPECT_GT(after, 0.9) << "unfolded: the link continues the previous one";
  EXPECT_NEAR(foldForce(Vec3d(2, 0, 0), pj, pk).length(), 0.0, 1e-12) << "a straight, even triple feels nothing";
}

TEST(LinkRules, LengthPreservationPullsLongLinksShorterAndPushesShortOnesLonger) {
  const Vec3d pj(0, 0, 0);
  const Vec3d longer(3, 0, 0), shorter(0.5, 0, 0);
  const Vec3d fl = lengthForce(longer, pj, 1.0), fs = lengthForce(shorter, pj, 1.0);
  EXPECT_NEAR((longer + fl - pj).length(), 1.0, 1e-12) << "(|r| − σ′) r/|r| lands at σ′";
  EXPECT_LT(fl.x(), 0.0);
  EXPECT_GT(fs.x(), 0.0);
  EXPECT_NEAR(lengthForce(Vec3d(0, 1, 0), pj, 1.0).length(), 0.0, 1e-12);
}

TEST(LinkRules, SeparationPushesCloseFliesApartAsTheFloatersDo) {
  const std::vector<Vec3f> pos = {Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0.51f, 0.5f, 0.5f), Vec3f(0.9f, 0.9f, 0.5f)};
  const std::vector<Vec3f> normal(3, Vec3f(0, 0, 1));
  DistributeLinksSettings s;
  s.sigma = 0.04;
  CellGrid grid;
  grid.build(pos, float(s.sigma), 1);
  const Vec3d f0 = separationForce(s, grid, pos, normal, 0), f1 = separationForce(s, grid, pos, normal, 1);
  EXPECT_LT(f0.x(), 0.0);
  EXPECT_GT(f1.x(), 0.0);
  EXPECT_NEAR((f0 + f1).length(), 0.0, 1e-9) << "equal and opposite";
  EXPECT_NEAR(separationForce(s, grid, pos, normal, 2).length(), 0.0, 0.0) << "beyond σ: nothing";
}

TEST(LinkRules, TheWeightedSumUsesOnlyTheRulesAFlyHasLinksFor) {
  // A hatch 0 → 1 → 2 folded at 1, and a loose fly 3 far away.
  const std::vector<Vec3f> pos = {Vec3f(0.2f, 0.2f, 0.5f), Vec3f(0.3f, 0.2f, 0.5f), Vec3f(0.22f, 0.24f, 0.5f),
                                  Vec3f(0.8f, 0.8f, 0.5f)};
  const std::vector<Vec3f> normal(4, Vec3f(0, 0, 1));
  const std::vector<LinkPair> link = {{-1, 1}, {0, 2}, {1, -1}, {-1, -1}};
  DistributeLinksSettings s;
  s.sigma = 0.01;  // no separation between the flies
  s.separation = s.straightening = s.alignment = s.length = 0.0;
  s.folding = 1.0;
  CellGrid grid;
  grid.build(pos, float(s.sigma), 1);
  const Vec3d f2 = linkRulesForce(s, grid, pos, normal, nullptr, nullptr, link, 2);
  EXPECT_NEAR((f2 - foldForce(Vec3d(pos[2]), Vec3d(pos[1]), Vec3d(pos[0]))).length(), 0.0, 1e-9);
  EXPECT_EQ(linkRulesForce(s, grid, pos, normal, nullptr, nullptr, link, 1).length(), 0.0) << "no prev(prev)";
  EXPECT_EQ(linkRulesForce(s, grid, pos, normal, nullptr, nullptr, link, 3).length(), 0.0) << "not linked";
}

// ---- Behaviours, visualiser, determinism

TEST(Links, StraighteningStraightensTheCylindersHatches) {
  const std::string only = "[[swarm.script]]\ntype = \"DistributeLinks\"\nsteps = 10\nseparation = 0.5\n"
                           "straightening = 0.5\nalignment = 0\nfolding = 0\nlength = 0.25\n";
  // A helix direction, 40° off the axis, which no lattice column follows.
  const std::string helix = "[0.84, 0, 1]";
  Ran before = test::runSceneText(cylinderScene("", "type = \"Links\"", false, helix), 2, Backend::Reference, "links.toml");
  Ran after = test::runSceneText(cylinderScene(only, "type = \"Links\"", false, helix), 2, Backend::Reference, "links.toml");
  const double t0 = meanTurn(before.scene.swarms[0].swarm), t1 = meanTurn(after.scene.swarms[0].swarm);
  std::printf("cylinder: mean turn between consecutive links %.1f° after linking, %.1f° after 10 DistributeLinks "
              "steps; axis alignment %.3f -> %.3f\n",
              t0, t1, axisAlignment(before.scene.swarms[0].swarm), axisAlignment(after.scene.swarms[0].swarm));
  EXPECT_LT(t1, t0);
  std::string why;
  EXPECT_TRUE(linksAreChains(after.scene.swarms[0].swarm.link.values, &why)) << why;
}

TEST(Links, ResultsDoNotDependOnTheThreadCount) {
  const std::string script = "[[swarm.script]]\ntype = \"DistributeLinks\"\nsteps = 5\n";
  Ran a = test::runSceneText(cylinderScene(script), 1, Backend::Reference, "links.toml");
  Ran b = test::runSceneText(cylinderScene(script), 3, Backend::Reference, "links.toml");
  const Swarm &sa = a.scene.swarms[0].swarm, &sb = b.scene.swarms[0].swarm;
  ASSERT_EQ(sa.size(), sb.size());
  for (size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa.link[i], sb.link[i]) << "fly " << i;
    ASSERT_EQ(sa.position[i], sb.position[i]) << "fly " << i;
  }
  const View va = sceneViews(a.scene, a.volumes).front(), vb = sceneViews(b.scene, b.volumes).front();
  const Drawing da = renderView(*a.session, a.scene, a.volumes, va, 1), db = renderView(*b.session, b.scene, b.volumes, vb, 3);
  ASSERT_EQ(da.marks.marks.size(), db.marks.marks.size());
  ASSERT_EQ(da.marks.points.size(), db.marks.points.size());
  for (size_t i = 0; i < da.marks.points.size(); ++i) {
    ASSERT_EQ(da.marks.points[i], db.marks.points[i]) << "point " << i;
  }
}

TEST(Links, TheVisualiserDrawsTheFrontHatchesAsPolylines) {
  Ran r = test::runSceneText(cylinderScene("", "type = \"Links\"\nwidth = \"0.3 pt\""), 2, Backend::Reference,
                             "links.toml");
  const View view = sceneViews(r.scene, r.volumes).front();
  const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  const Swarm& s = r.scene.swarms[0].swarm;
  size_t strokes = 0, points = 0;
  for (const auto& m : d.marks.marks)
    if (m.kind == Mark::Kind::Stroke) {
      ++strokes;
      points += m.count;
    }
  const auto st = measureLinks(DirectionSource{}, s.position, s.normal, nullptr, nullptr, s.link.values);
  std::printf("Links: %zu strokes, %zu points for %zu hatches\n", strokes, points, st.hatches);
  EXPECT_GT(strokes, st.hatches / 4) << "about half the hatches face the eye";
  EXPECT_LT(strokes, st.hatches * 2);
  EXPECT_GT(double(points) / double(strokes), 3.0) << "polylines, not single segments";
}

TEST(Links, MissingInputsAreNamed) {
  test::expectBadInput(
      [] {
        test::runSceneText(
            "[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"x.svg\"]\n[[swarm]]\nname = \"b\"\n[[swarm.script]]\n"
            "type = \"InitIsoBruteforce\"\niso = 128\nstep = 0.05\n[[swarm.script]]\ntype = \"LinkHatches\"\n"
            "direction = \"field\"\n[swarm.visualiser]\ntype = \"Links\"\n");
      },
      {"d1", "SmoothField"});
  test::expectBadInput(
      [] {
        test::runSceneText(
            "[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"x.svg\"]\n[[swarm]]\nname = \"b\"\n[[swarm.script]]\n"
            "type = \"InitIsoBruteforce\"\niso = 128\nstep = 0.05\n[[swarm.script]]\ntype = \"DistributeLinks\"\n"
            "[swarm.visualiser]\ntype = \"Links\"\n");
      },
      {"link", "LinkHatches"});
}
