// Composition of swarms into one drawing (output/compose.h): depth-tested
// swarms interleave far to near, swarms without depth test are painted whole
// under or over that block by draw order, ties keep draw order then write
// order, interleave = false gives one run per swarm, and marks move by the
// printable box's corner. Also the MarkList and Drawing primitives.
#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/file_io.h"
#include "output/compose.h"
#include "output/writer.h"
#include "test_support.h"

using namespace vf;

namespace {

// These tests are about the depth-order rule across swarms: interleave on
// (the scene default is one layer per swarm).
Composition interleaved() {
  Composition c;
  c.interleave = true;
  return c;
}

// A swarm whose dots are tagged by their colour, so a mark's origin can be
// read back after composition: red = the swarm's tag, green = the order its
// visualiser wrote it. All dots lie on one spot unless told otherwise, so they
// overlap and composition must keep their strict depth order.
SwarmMarks swarm(const std::string& name, int order, bool depthTest, const std::vector<float>& depths, int tag,
                 float x = 50, float y = 50) {
  SwarmMarks s;
  s.name = name;
  s.order = order;
  s.depthTest = depthTest;
  for (size_t k = 0; k < depths.size(); ++k) s.marks.dot(x, y, 2.0f, Colour{double(tag), double(k), 0, 1}, depths[k]);
  return s;
}

// "A0" for the first mark written by swarm A, etc.
std::vector<std::string> paintOrder(const Drawing& d) {
  std::vector<std::string> out;
  for (const Mark& m : d.marks.marks) out.push_back(d.layers.at(m.layer).name + std::to_string(int(m.colour.g)));
  return out;
}

using Strings = std::vector<std::string>;

std::vector<std::pair<uint16_t, size_t>> runShape(const Drawing& d) {
  std::vector<std::pair<uint16_t, size_t>> out;
  for (const auto& r : d.runs()) out.push_back({r.layer, r.end - r.begin});
  return out;
}

}  // namespace

TEST(Compose, DepthTestedSwarmsInterleaveFarToNear) {
  const Drawing d = compose({swarm("A", 0, true, {5, 3, 1}, 0), swarm("B", 1, true, {4, 2, 6}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"B2", "A0", "B0", "A1", "B1", "A2"}));
  ASSERT_EQ(d.layers.size(), 2u);
  EXPECT_EQ(d.layers[0].name, "A");
  EXPECT_EQ(d.layers[1].name, "B");
  for (size_t i = 1; i < d.marks.size(); ++i) EXPECT_GE(d.marks.marks[i - 1].depth, d.marks.marks[i].depth);
  // Every change of swarm is a new run.
  EXPECT_EQ(runShape(d), (std::vector<std::pair<uint16_t, size_t>>{{1, 1}, {0, 1}, {1, 1}, {0, 1}, {1, 1}, {0, 1}}));
}

TEST(Compose, DrawOrderDoesNotOverrideDepthWithinTheBlock) {
  // B draws "on top" (higher order) but both are depth-tested: its far marks
  // still go under A's near ones.
  const Drawing d = compose({swarm("A", 9, true, {1}, 0), swarm("B", 0, true, {2, 0.5f}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"B0", "A0", "B1"}));
}

TEST(Compose, SwarmWithoutDepthTestIsPaintedWholeUnderTheBlockWhenItComesFirst) {
  // C (no depth test) draws before the first depth-tested swarm: under the
  // block, its marks in the order written however deep they are.
  const Drawing d = compose({swarm("A", 1, true, {5, 1}, 0), swarm("B", 2, true, {3}, 1), swarm("C", 0, false, {0, 9, 4}, 2)},
                            interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"C0", "C1", "C2", "A0", "B0", "A1"}));
  EXPECT_EQ(runShape(d), (std::vector<std::pair<uint16_t, size_t>>{{2, 3}, {0, 1}, {1, 1}, {0, 1}}));
}

TEST(Compose, SwarmWithoutDepthTestIsPaintedWholeOverTheBlockOtherwise) {
  // Last in draw order: over everything.
  Drawing d = compose({swarm("C", 5, false, {0, 9, 4}, 2), swarm("A", 1, true, {5, 1}, 0), swarm("B", 2, true, {3}, 1)},
                      interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"A0", "B0", "A1", "C0", "C1", "C2"}));
  // Between two depth-tested swarms in draw order: still over the whole block,
  // which is painted at the place of the first depth-tested swarm.
  d = compose({swarm("A", 0, true, {5, 1}, 0), swarm("C", 1, false, {0, 9}, 2), swarm("B", 2, true, {3}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"A0", "B0", "A1", "C0", "C1"}));
  // Equal order with the first depth-tested swarm: scene position decides.
  d = compose({swarm("A", 0, true, {5, 1}, 0), swarm("C", 0, false, {0}, 2)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"A0", "A1", "C0"}));
  d = compose({swarm("C", 0, false, {0}, 2), swarm("A", 0, true, {5, 1}, 0)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"C0", "A0", "A1"}));
}

TEST(Compose, SeveralSwarmsWithoutDepthTestKeepDrawOrderAroundTheBlock) {
  const Drawing d = compose({swarm("A", 2, true, {1, 2}, 0), swarm("X", 3, false, {7}, 1), swarm("Y", 1, false, {8}, 2),
                             swarm("Z", 0, false, {9}, 3), swarm("W", 4, false, {6}, 4)},
                            interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"Z0", "Y0", "A1", "A0", "X0", "W0"}));
}

TEST(Compose, TiesKeepDrawOrderThenWriteOrder) {
  // All depths equal: B draws first (order 0), then A; each in write order.
  Drawing d = compose({swarm("A", 1, true, {2, 2, 2}, 0), swarm("B", 0, true, {2, 2}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"B0", "B1", "A0", "A1", "A2"}));
  // Equal order: scene position is the draw order.
  d = compose({swarm("A", 0, true, {2, 2}, 0), swarm("B", 0, true, {2, 2}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"A0", "A1", "B0", "B1"}));
  // Mixed: ties broken only among equal depths.
  d = compose({swarm("A", 1, true, {3, 1, 3}, 0), swarm("B", 0, true, {1, 3}, 1)}, interleaved());
  EXPECT_EQ(paintOrder(d), (Strings{"B1", "A0", "A2", "B0", "A1"}));
}

TEST(Compose, WithoutInterleaveEachSwarmIsOneRun) {
  Composition c = interleaved();
  c.interleave = false;
  const Drawing d = compose({swarm("A", 1, true, {5, 3, 1}, 0), swarm("B", 0, true, {4, 2, 6}, 1),
                             swarm("C", 2, false, {0, 9}, 2)},
                            c);
  // Draw order B, A, C; B and A each sorted far to near on its own.
  EXPECT_EQ(paintOrder(d), (Strings{"B2", "B0", "B1", "A0", "A1", "A2", "C0", "C1"}));
  EXPECT_EQ(runShape(d), (std::vector<std::pair<uint16_t, size_t>>{{1, 3}, {0, 3}, {2, 2}}));
  // A swarm without depth test between them stays at its place.
  const Drawing e = compose({swarm("A", 0, true, {1, 2}, 0), swarm("C", 1, false, {0, 9}, 2), swarm("B", 2, true, {4, 3}, 1)}, c);
  EXPECT_EQ(paintOrder(e), (Strings{"A1", "A0", "C0", "C1", "B0", "B1"}));
  EXPECT_EQ(e.runs().size(), 3u);
}

TEST(Compose, LayersFollowSceneOrderAndEmptySwarmsKeepTheirLayer) {
  const Drawing d = compose({swarm("first", 3, true, {}, 0), swarm("second", 0, true, {1}, 1), swarm("third", 1, false, {}, 2)},
                            interleaved());
  ASSERT_EQ(d.layers.size(), 3u);
  EXPECT_EQ(d.layers[0].name, "first");
  EXPECT_EQ(d.layers[2].name, "third");
  ASSERT_EQ(d.marks.size(), 1u);
  EXPECT_EQ(d.marks.marks[0].layer, 1);
  EXPECT_TRUE(compose({}, interleaved()).marks.empty());
  EXPECT_TRUE(compose({}, interleaved()).runs().empty());
}

TEST(Compose, MarksMoveByTheClipBoxCornerAndKeepTheirGeometry) {
  SwarmMarks a;
  a.name = "a";
  a.marks.dot(10, 20, 1.5f, Colour{1, 0, 0, 1}, 3);
  a.marks.stroke({{0, 0}, {5, 5}, {10, 0}}, 0.7f, Colour{0, 1, 0, 1}, 2);
  a.marks.fill({{1, 1}, {2, 1}, {2, 2}}, Colour{0, 0, 1, 0.5}, 1);
  SwarmMarks b;
  b.name = "b";
  b.marks.dot(30, 40, 2.0f, Colour{}, 2.5f);
  Composition c = interleaved();
  c.width = 300;
  c.height = 200;
  c.clip = {25, 12.5, 250, 175};
  c.background = {0.9, 0.8, 0.7, 1};
  const Drawing d = compose({a, b}, c);
  EXPECT_DOUBLE_EQ(d.width, 300);
  EXPECT_DOUBLE_EQ(d.height, 200);
  EXPECT_DOUBLE_EQ(d.clip.x, 25);
  EXPECT_DOUBLE_EQ(d.clip.height, 175);
  EXPECT_DOUBLE_EQ(d.background.g, 0.8);
  ASSERT_EQ(d.marks.size(), 4u);
  // These marks do not overlap, so their order is free (see the regrouping
  // tests); find each by its kind and layer.
  auto find = [&](Mark::Kind k, uint16_t layer) {
    for (const Mark& m : d.marks.marks)
      if (m.kind == k && m.layer == layer) return m;
    ADD_FAILURE() << "mark missing";
    return Mark{};
  };
  const Mark dotA = find(Mark::Kind::Dot, 0), dotB = find(Mark::Kind::Dot, 1);
  const Mark stroke = find(Mark::Kind::Stroke, 0), fill = find(Mark::Kind::Fill, 0);
  EXPECT_FLOAT_EQ(d.marks.point(dotA)[0], 35);
  EXPECT_FLOAT_EQ(d.marks.point(dotA)[1], 32.5);
  EXPECT_FLOAT_EQ(dotA.size, 1.5f);
  EXPECT_FLOAT_EQ(dotA.depth, 3);
  EXPECT_DOUBLE_EQ(dotA.colour.r, 1.0);
  EXPECT_FLOAT_EQ(d.marks.point(dotB)[0], 55);
  EXPECT_FLOAT_EQ(d.marks.point(dotB)[1], 52.5);
  EXPECT_FLOAT_EQ(dotB.size, 2.0f);
  ASSERT_EQ(stroke.count, 3u);
  EXPECT_FLOAT_EQ(d.marks.point(stroke, 0)[0], 25);
  EXPECT_FLOAT_EQ(d.marks.point(stroke, 1)[0], 30);
  EXPECT_FLOAT_EQ(d.marks.point(stroke, 1)[1], 17.5);
  EXPECT_FLOAT_EQ(d.marks.point(stroke, 2)[0], 35);
  EXPECT_FLOAT_EQ(d.marks.point(stroke, 2)[1], 12.5);
  EXPECT_FLOAT_EQ(stroke.size, 0.7f);
  ASSERT_EQ(fill.count, 3u);
  EXPECT_FLOAT_EQ(d.marks.point(fill, 2)[0], 27);
  EXPECT_FLOAT_EQ(d.marks.point(fill, 2)[1], 14.5);
  EXPECT_DOUBLE_EQ(fill.colour.a, 0.5);
  EXPECT_EQ(d.marks.points.size(), 8u);
  // Without margins nothing moves.
  const Drawing z = compose({a}, interleaved());
  EXPECT_FLOAT_EQ(z.marks.point(z.marks.marks[0])[0], 10);
  EXPECT_FLOAT_EQ(z.marks.point(z.marks.marks[0])[1], 20);
}

TEST(Compose, TheInputsAreLeftUntouched) {
  const std::vector<SwarmMarks> in{swarm("A", 0, true, {1, 2}, 0), swarm("B", 0, true, {3}, 1)};
  Composition c = interleaved();
  c.clip = {10, 10, 100, 100};
  compose(in, c);
  EXPECT_FLOAT_EQ(in[0].marks.point(in[0].marks.marks[0])[0], 50.0f);
  EXPECT_EQ(in[0].marks.marks[1].layer, 0);
  EXPECT_EQ(in[1].marks.marks[0].layer, 0) << "layers are set on the copies";
}

TEST(MarkList, ShortPolylinesAndPolygonsAreDroppedAndCountsByKind) {
  MarkList ml;
  ml.stroke({{0, 0}}, 1, Colour{}, 0);
  ml.fill({{0, 0}, {1, 1}}, Colour{}, 0);
  EXPECT_TRUE(ml.empty());
  EXPECT_TRUE(ml.points.empty());
  ml.dot(1, 2, 0.5f, Colour{}, 1);
  ml.stroke({{0, 0}, {1, 1}}, 1, Colour{}, 0);
  ml.fill({{0, 0}, {1, 1}, {1, 0}}, Colour{}, 0);
  ml.dot(3, 4, 0.5f, Colour{}, 1);
  EXPECT_EQ(ml.size(), 4u);
  EXPECT_EQ(ml.count(Mark::Kind::Dot), 2u);
  EXPECT_EQ(ml.count(Mark::Kind::Stroke), 1u);
  EXPECT_EQ(ml.count(Mark::Kind::Fill), 1u);
  EXPECT_EQ(ml.points.size(), 7u);
  EXPECT_EQ(ml.marks[3].first, 6u);
  EXPECT_FLOAT_EQ(ml.point(ml.marks[3])[1], 4);
  MarkList other;
  other.append(ml.marks[2], ml, 7);
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other.marks[0].layer, 7);
  EXPECT_EQ(other.marks[0].first, 0u);
  EXPECT_EQ(other.marks[0].count, 3u);
  EXPECT_FLOAT_EQ(other.point(other.marks[0], 2)[0], 1);
}

TEST(Drawing, RunsAreMaximalSpansOfOneLayer) {
  Drawing d;
  EXPECT_TRUE(d.runs().empty());
  for (uint16_t l : {0, 0, 2, 2, 2, 0, 1, 1}) {
    d.marks.dot(0, 0, 1, Colour{}, 0);
    d.marks.marks.back().layer = l;
  }
  d.marks.stroke({{0, 0}, {1, 1}}, 1, Colour{}, 0);
  d.marks.marks.back().layer = 1;
  const auto runs = d.runs();
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].layer, 0);
  EXPECT_EQ(runs[0].begin, 0u);
  EXPECT_EQ(runs[0].end, 2u);
  EXPECT_EQ(runs[1].layer, 2);
  EXPECT_EQ(runs[1].begin, 2u);
  EXPECT_EQ(runs[1].end, 5u);
  EXPECT_EQ(runs[2].layer, 0);
  EXPECT_EQ(runs[2].end, 6u);
  EXPECT_EQ(runs[3].layer, 1);
  EXPECT_EQ(runs[3].begin, 6u);
  EXPECT_EQ(runs[3].end, 9u) << "marks of any kind share a run";
  EXPECT_EQ(d.dotCount(), 8u);
  EXPECT_EQ(d.markCount(), 9u);
}

// ---------------------------------------------------------------------------
// Regrouping (rule 2, second half): marks that do not overlap on the page are
// gathered into as few runs per swarm as possible; overlapping marks keep the
// strict far-to-near order.

namespace {

using vf::test::SplitMix;

struct Box { double x0, y0, x1, y1; };
Box boxOf(const MarkList& ml, const Mark& m) {
  Box b{1e30, 1e30, -1e30, -1e30};
  for (uint32_t k = 0; k < m.count; ++k) {
    const auto& p = ml.point(m, k);
    b = {std::min(b.x0, double(p[0])), std::min(b.y0, double(p[1])), std::max(b.x1, double(p[0])), std::max(b.y1, double(p[1]))};
  }
  const double grow = m.kind == Mark::Kind::Dot ? m.size : m.kind == Mark::Kind::Stroke ? 0.5 * m.size : 0.0;
  return {b.x0 - grow, b.y0 - grow, b.x1 + grow, b.y1 + grow};
}
bool overlap(const Box& a, const Box& b) { return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1; }

// Checks that `d` paints every mark of `swarms` (all depth-tested, tagged by
// colour as swarm(...) does) once, and every two whose boxes overlap in the
// strict order: depth far to near, then draw order, then write order.
void expectStrictWhereOverlapping(const std::vector<SwarmMarks>& swarms, const Drawing& d) {
  struct Key { float depth; uint32_t rank, index; uint16_t swarm; };
  std::vector<uint32_t> order(swarms.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return swarms[a].order < swarms[b].order; });
  std::vector<uint32_t> rankOf(swarms.size());
  for (uint32_t r = 0; r < order.size(); ++r) rankOf[order[r]] = r;
  std::vector<Key> strict;
  for (uint16_t s = 0; s < swarms.size(); ++s)
    for (uint32_t i = 0; i < swarms[s].marks.size(); ++i) strict.push_back({swarms[s].marks.marks[i].depth, rankOf[s], i, s});
  std::sort(strict.begin(), strict.end(), [](const Key& a, const Key& b) {
    if (a.depth != b.depth) return a.depth > b.depth;
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.index < b.index;
  });
  // Where each (swarm, index) ended up.
  std::vector<std::vector<long>> at(swarms.size());
  for (size_t s = 0; s < swarms.size(); ++s) at[s].assign(swarms[s].marks.size(), -1);
  ASSERT_EQ(d.marks.size(), strict.size());
  for (size_t k = 0; k < d.marks.size(); ++k) {
    const Mark& m = d.marks.marks[k];
    const size_t s = size_t(m.colour.r), i = size_t(m.colour.g);
    ASSERT_EQ(m.layer, s);
    ASSERT_EQ(at[s][i], -1) << "mark painted twice";
    at[s][i] = long(k);
  }
  size_t pairs = 0;
  for (size_t a = 0; a < strict.size(); ++a) {
    const auto& ka = strict[a];
    const Box ba = boxOf(swarms[ka.swarm].marks, swarms[ka.swarm].marks.marks[ka.index]);
    for (size_t b = a + 1; b < strict.size(); ++b) {
      const auto& kb = strict[b];
      if (!overlap(ba, boxOf(swarms[kb.swarm].marks, swarms[kb.swarm].marks.marks[kb.index]))) continue;
      ++pairs;
      EXPECT_LT(at[ka.swarm][ka.index], at[kb.swarm][kb.index])
          << "overlapping marks out of depth order: swarm " << ka.swarm << " #" << ka.index << " (depth " << ka.depth
          << ") and swarm " << kb.swarm << " #" << kb.index << " (depth " << kb.depth << ")";
    }
  }
  EXPECT_GT(pairs, 0u) << "the test should have overlapping marks";
}

SwarmMarks scattered(const std::string& name, int order, int tag, size_t n, double x0, double x1, SplitMix& rng) {
  SwarmMarks s;
  s.name = name;
  s.order = order;
  for (size_t k = 0; k < n; ++k)
    s.marks.dot(float(x0 + (x1 - x0) * rng.next()), float(100 * rng.next()), float(0.5 + 2 * rng.next()),
                Colour{double(tag), double(k), 0, 1}, float(10 * rng.next()));
  return s;
}

}  // namespace

TEST(Compose, SwarmsThatDoNotOverlapBecomeOneRunEach) {
  SplitMix rng{11};
  // Depths interleave completely, but A lies on the left of the page and B on the right.
  const std::vector<SwarmMarks> in{scattered("A", 0, 0, 200, 0, 35, rng), scattered("B", 1, 1, 200, 65, 100, rng)};
  Composition c = interleaved();
  c.clip = {0, 0, 100, 100};
  const Drawing d = compose(in, c);
  ASSERT_EQ(d.runs().size(), 2u) << "one run per swarm";
  for (const auto& r : d.runs())
    for (size_t i = r.begin + 1; i < r.end; ++i)
      EXPECT_GE(d.marks.marks[i - 1].depth, d.marks.marks[i].depth) << "a swarm's run stays far to near";
  EXPECT_EQ(d.marks.size(), 400u);
}

TEST(Compose, OverlappingMarksKeepTheStrictDepthOrder) {
  for (uint64_t seed : {1, 2, 3}) {
    SplitMix rng{seed};
    // Three swarms over one area, dense enough that many marks overlap, and
    // one that only reaches into part of it.
    const std::vector<SwarmMarks> in{scattered("A", 1, 0, 150, 0, 100, rng), scattered("B", 0, 1, 150, 0, 100, rng),
                                     scattered("C", 1, 2, 150, 40, 60, rng)};
    Composition c = interleaved();
    c.clip = {0, 0, 100, 100};
    const Drawing d = compose(in, c);
    expectStrictWhereOverlapping(in, d);
    // Fewer runs than the strict order has (that is the point of regrouping).
    size_t strictRuns = 0;
    {
      std::vector<std::pair<float, int>> all;
      for (int s = 0; s < 3; ++s)
        for (const Mark& m : in[size_t(s)].marks.marks) all.push_back({m.depth, s});
      std::stable_sort(all.begin(), all.end(), [](auto& a, auto& b) { return a.first > b.first; });
      for (size_t i = 0; i < all.size(); ++i) strictRuns += i == 0 || all[i].second != all[i - 1].second;
    }
    EXPECT_LT(d.runs().size(), strictRuns) << "seed " << seed;
  }
}

TEST(Compose, StrokesAndFillsKeepTheirOrderWithTheDotsTheyCross) {
  SwarmMarks a;
  a.name = "A";
  a.marks.stroke({{0, 50}, {100, 50}}, 1.0f, Colour{0, 0, 0, 1}, 5);  // across the page at y = 50
  a.marks.fill({{40, 80}, {60, 80}, {50, 95}}, Colour{0, 1, 0, 1}, 2);
  SwarmMarks b;
  b.name = "B";
  b.order = 1;
  for (int k = 0; k < 10; ++k) b.marks.dot(float(5 + 10 * k), 50.5f, 0.8f, Colour{1, double(k), 0, 1}, k % 2 ? 6.0f : 4.0f);
  b.marks.dot(50, 88, 1, Colour{1, 10, 0, 1}, 3);  // on the fill, farther than it
  b.marks.dot(5, 10, 1, Colour{1, 11, 0, 1}, 1);   // far from everything
  Composition c = interleaved();
  c.clip = {0, 0, 100, 100};
  const Drawing d = compose({a, b}, c);
  long strokeAt = -1, fillAt = -1;
  for (size_t k = 0; k < d.marks.size(); ++k) {
    if (d.marks.marks[k].kind == Mark::Kind::Stroke) strokeAt = long(k);
    if (d.marks.marks[k].kind == Mark::Kind::Fill) fillAt = long(k);
  }
  ASSERT_GE(strokeAt, 0);
  ASSERT_GE(fillAt, 0);
  for (size_t k = 0; k < d.marks.size(); ++k) {
    const Mark& m = d.marks.marks[k];
    if (m.kind != Mark::Kind::Dot) continue;
    const int i = int(m.colour.g);
    if (i < 10) EXPECT_EQ(long(k) < strokeAt, i % 2 == 1) << "dot " << i << ": farther dots go under the stroke, nearer over it";
    if (i == 10) EXPECT_LT(long(k), fillAt) << "the dot under the fill";
  }
}

namespace {

// B1 far (depth 3) away on the right; A1 (depth 2) and B2 near (depth 1) side
// by side with `gap` points between their boxes, across the grid-cell
// boundary at x = 38.4615 (cells of 4 pt on a 100 pt page). Regrouping
// paints B1, B2, A1; the strict order is B1, A1, B2.
struct AdjacentPair {
  SwarmMarks a, b;
  Drawing regrouped, strict;
};
AdjacentPair adjacentPair(float gap) {
  AdjacentPair r;
  r.a.name = "A";
  r.a.marks.dot(37.45f, 50, 1, Colour{0, 0, 0, 1}, 2);
  r.b.name = "B";
  r.b.order = 1;
  r.b.marks.dot(80, 50, 1, Colour{1, 0, 0, 1}, 3);
  r.b.marks.dot(38.45f + gap + 1, 50, 1, Colour{1, 0, 0, 1}, 1);
  Composition c = interleaved();
  c.width = c.height = 100;
  c.clip = {0, 0, 100, 100};
  r.regrouped = compose({r.a, r.b}, c);
  r.strict.width = r.strict.height = 100;
  r.strict.clip = c.clip;
  r.strict.layers = {{"A"}, {"B"}};
  r.strict.marks.append(r.b.marks.marks[0], r.b.marks, 1);
  r.strict.marks.append(r.a.marks.marks[0], r.a.marks, 0);
  r.strict.marks.append(r.b.marks.marks[1], r.b.marks, 1);
  return r;
}

bool samePng(const Drawing& x, const Drawing& y, const std::string& dir) {
  writeDrawing(x, dir + "/x.png");
  writeDrawing(y, dir + "/y.png");
  return readFileText(dir + "/x.png") == readFileText(dir + "/y.png");
}

}  // namespace

TEST(Compose, RegroupingKeepsTheRasterPictureWhenMarksArePixelsApart) {
  const AdjacentPair p = adjacentPair(12.0f);  // 12 pt = 33 pixels at 200 dpi
  ASSERT_EQ(p.regrouped.runs().size(), 2u) << "the near B dot joins B's first run";
  EXPECT_EQ(p.regrouped.marks.marks[2].layer, 0) << "A is painted last";
  EXPECT_TRUE(samePng(p.regrouped, p.strict, test::scratchDir()));
}

TEST(Compose, RegroupingKeepsTheRasterPictureOfTheStrictDepthOrder) {
  // Found by this test: overlap was once judged on the marks' exact boxes,
  // but antialiasing spreads a mark over every pixel it touches, so two marks
  // of different swarms a hair apart across a grid-cell boundary could swap
  // order and change the PNG. Marks now count as overlapping within a pixel.
  for (float gap : {0.0f, 0.02f, 0.2f, 0.5f, 1.0f, 2.0f, 4.0f})
    EXPECT_TRUE(samePng(adjacentPair(gap).regrouped, adjacentPair(gap).strict, test::scratchDir()))
        << "regrouping changed the antialiased pixels between marks " << gap << " pt apart";
}
