#include "drawing/compose.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"

namespace vf {

namespace {

struct Ref {
  float depth;
  uint32_t rank;  // the swarm's place in draw order
  uint32_t index;
  uint16_t swarm;
};

void sortFarToNear(std::vector<Ref>& refs) {
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    if (a.depth != b.depth) return a.depth > b.depth;
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.index < b.index;
  });
}

void moveToPage(Drawing& d) {
  const float dx = float(d.clip.x), dy = float(d.clip.y);
  if (dx == 0 && dy == 0) return;
  for (auto& p : d.marks.points) {
    p[0] += dx;
    p[1] += dy;
  }
}

}  // namespace

Drawing compose(const std::vector<SwarmMarks>& swarms, const Composition& c) {
  if (swarms.size() > 65535) internalError("compose: too many swarms");
  Drawing d;
  d.width = c.width;
  d.height = c.height;
  d.clip = c.clip;
  d.background = c.background;
  size_t marks = 0, points = 0;
  for (const auto& s : swarms) {
    d.layers.push_back({s.name});
    marks += s.marks.size();
    points += s.marks.points.size();
  }
  d.marks.reserve(marks, points);

  std::vector<uint32_t> order(swarms.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return swarms[a].order < swarms[b].order; });

  auto paintWhole = [&](uint32_t s) {
    for (const auto& m : swarms[s].marks.marks) d.marks.append(m, swarms[s].marks, uint16_t(s));
  };
  auto paintSorted = [&](std::vector<Ref>& refs) {
    sortFarToNear(refs);
    for (const auto& r : refs) d.marks.append(swarms[r.swarm].marks.marks[r.index], swarms[r.swarm].marks, r.swarm);
  };
  auto refsOf = [&](uint32_t s, uint32_t rank, std::vector<Ref>& refs) {
    const auto& ms = swarms[s].marks.marks;
    for (uint32_t i = 0; i < ms.size(); ++i) refs.push_back({ms[i].depth, rank, i, uint16_t(s)});
  };

  if (!c.interleave) {
    for (uint32_t rank = 0; rank < order.size(); ++rank) {
      const uint32_t s = order[rank];
      if (!swarms[s].depthTest) {
        paintWhole(s);
        continue;
      }
      std::vector<Ref> refs;
      refsOf(s, rank, refs);
      paintSorted(refs);
    }
    moveToPage(d);
    return d;
  }

  bool blockPainted = false;
  for (uint32_t rank = 0; rank < order.size(); ++rank) {
    const uint32_t s = order[rank];
    if (!swarms[s].depthTest) {
      paintWhole(s);
      continue;
    }
    if (blockPainted) continue;
    std::vector<Ref> refs;
    for (uint32_t r = rank; r < order.size(); ++r)
      if (swarms[order[r]].depthTest) refsOf(order[r], r, refs);
    paintSorted(refs);
    blockPainted = true;
  }
  moveToPage(d);
  return d;
}

}  // namespace vf
