#include "output/compose.h"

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

// The page box a mark can paint into.
struct Box { float x0, y0, x1, y1; };
Box boundsOf(const Mark& m, const MarkList& ml, float pixel) {
  Box b{1e30f, 1e30f, -1e30f, -1e30f};
  for (uint32_t k = 0; k < m.count; ++k) {
    const auto& p = ml.point(m, k);
    b = {std::min(b.x0, p[0]), std::min(b.y0, p[1]), std::max(b.x1, p[0]), std::max(b.y1, p[1])};
  }
  const float grow = pixel + (m.kind == Mark::Kind::Dot ? m.size : m.kind == Mark::Kind::Stroke ? 0.5f * m.size : 0.0f);
  return {b.x0 - grow, b.y0 - grow, b.x1 + grow, b.y1 + grow};
}

// Reorders far-to-near marks of several swarms into as few runs of one swarm
// as occlusion allows. Only marks that overlap on the page need their
// back-to-front order; any two that do not may be painted in either order
// with the same result. So each mark joins the earliest run of its own swarm
// that comes after every run holding an overlapping mark of another swarm
// (and not before its own swarm's overlapping marks), else starts a new run.
// Overlap is judged conservatively, by shared cells of a grid over the page,
// so the picture is exactly that of the strict depth order.
std::vector<Ref> fewestRuns(const std::vector<Ref>& sorted, const std::vector<SwarmMarks>& swarms, double width,
                            double height, float pixel) {
  if (std::all_of(sorted.begin(), sorted.end(), [&](const Ref& r) { return r.swarm == sorted.front().swarm; }))
    return sorted;
  const size_t layers = swarms.size();
  // About two typical marks per cell side: coarse enough to stay cheap,
  // fine enough that far-apart marks do not look overlapping.
  double typical = 0;
  size_t sampled = 0;
  for (size_t i = 0; i < sorted.size(); i += std::max<size_t>(1, sorted.size() / 1024), ++sampled) {
    const Box b = boundsOf(swarms[sorted[i].swarm].marks.marks[sorted[i].index], swarms[sorted[i].swarm].marks, pixel);
    typical += std::max(b.x1 - b.x0, b.y1 - b.y0);
  }
  const double cell = std::max(0.25, 2.0 * typical / double(sampled));
  const int nx = std::clamp(int(width / cell) + 1, 1, 4096), ny = std::clamp(int(height / cell) + 1, 1, 4096);
  const double kx = nx / std::max(width, 1e-9), ky = ny / std::max(height, 1e-9);
  // Per cell and swarm, the latest run holding a mark there (-1: none).
  std::vector<int32_t> last(size_t(nx) * size_t(ny) * layers, -1);
  std::vector<uint16_t> runLayer;
  std::vector<std::vector<uint32_t>> runMarks;      // indices into `sorted`
  std::vector<std::vector<int32_t>> runsOfLayer(layers);
  for (uint32_t i = 0; i < sorted.size(); ++i) {
    const Ref& r = sorted[i];
    const Box b = boundsOf(swarms[r.swarm].marks.marks[r.index], swarms[r.swarm].marks, pixel);
    const int x0 = std::clamp(int(b.x0 * kx), 0, nx - 1), x1 = std::clamp(int(b.x1 * kx), 0, nx - 1);
    const int y0 = std::clamp(int(b.y0 * ky), 0, ny - 1), y1 = std::clamp(int(b.y1 * ky), 0, ny - 1);
    int32_t after = -1;  // must be painted in a run later than this one
    int32_t own = -1;    // and no earlier than this run of its own swarm
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const int32_t* c = &last[(size_t(y) * nx + x) * layers];
        for (size_t l = 0; l < layers; ++l) {
          if (l == r.swarm) own = std::max(own, c[l]);
          else after = std::max(after, c[l]);
        }
      }
    const auto& mine = runsOfLayer[r.swarm];
    auto it = std::upper_bound(mine.begin(), mine.end(), std::max(after, own - 1));
    int32_t run;
    if (it != mine.end()) {
      run = *it;
    } else {
      run = int32_t(runLayer.size());
      runLayer.push_back(r.swarm);
      runMarks.emplace_back();
      runsOfLayer[r.swarm].push_back(run);
    }
    runMarks[size_t(run)].push_back(i);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        int32_t& c = last[(size_t(y) * nx + x) * layers + r.swarm];
        c = std::max(c, run);
      }
  }
  std::vector<Ref> out;
  out.reserve(sorted.size());
  for (const auto& marks : runMarks)
    for (uint32_t i : marks) out.push_back(sorted[i]);
  return out;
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
    if (c.interleave) refs = fewestRuns(refs, swarms, c.clip.width, c.clip.height, float(std::max(c.pixel, 0.0)));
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
