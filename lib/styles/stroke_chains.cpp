#include "styles/stroke_chains.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace vf {

namespace {

// Segments of the kept strokes in cells of `cell` points.
class SegmentGrid {
 public:
  explicit SegmentGrid(double cell) : cell_(cell) {}
  // A point past one of a stroke's ends is not beside the stroke but along
  // it, where the next piece carries on: the segments within two covers of
  // an end (arc length) do not cover what lies beyond that end's half-plane.
  struct End { bool near = false; PagePoint at{}; std::array<double, 2> out{}; };
  void add(const PagePoint& a, const PagePoint& b, const End& start, const End& end) {
    const size_t id = segs_.size();
    segs_.push_back({a, b, start, end});
    const long x0 = key(std::min(a[0], b[0])), x1 = key(std::max(a[0], b[0]));
    const long y0 = key(std::min(a[1], b[1])), y1 = key(std::max(a[1], b[1]));
    for (long x = x0; x <= x1; ++x)
      for (long y = y0; y <= y1; ++y) cells_[pack(x, y)].push_back(id);
  }
  // Whether p lies within `r` (<= cell) of a kept segment.
  bool near(const PagePoint& p, double r) const {
    const long cx = key(p[0]), cy = key(p[1]);
    for (long x = cx - 1; x <= cx + 1; ++x)
      for (long y = cy - 1; y <= cy + 1; ++y) {
        auto it = cells_.find(pack(x, y));
        if (it == cells_.end()) continue;
        for (size_t id : it->second)
          if (distance(p, segs_[id]) < r) return true;
      }
    return false;
  }

 private:
  long key(double v) const { return long(std::floor(v / cell_)); }
  static long long pack(long x, long y) { return (static_cast<long long>(x) << 32) ^ static_cast<long long>(uint32_t(y)); }
  struct Seg { PagePoint a, b; End start, end; };
  static bool beyond(const PagePoint& p, const End& e) {
    return e.near && (p[0] - e.at[0]) * e.out[0] + (p[1] - e.at[1]) * e.out[1] > 0;
  }
  static double distance(const PagePoint& p, const Seg& s) {
    if (beyond(p, s.start) || beyond(p, s.end)) return std::numeric_limits<double>::infinity();
    const double ux = s.b[0] - s.a[0], uy = s.b[1] - s.a[1], vx = p[0] - s.a[0], vy = p[1] - s.a[1];
    const double l2 = ux * ux + uy * uy;
    const double t = l2 > 0 ? std::clamp((ux * vx + uy * vy) / l2, 0.0, 1.0) : 0.0;
    return std::hypot(vx - t * ux, vy - t * uy);
  }
  double cell_;
  std::vector<Seg> segs_;
  std::unordered_map<long long, std::vector<size_t>> cells_;
};

// Unit direction leaving a polyline at its start (end = false) or its end.
std::array<double, 2> outward(const std::vector<PagePoint>& p, bool end) {
  const PagePoint& a = end ? p[p.size() - 1] : p[0];
  const PagePoint& b = end ? p[p.size() - 2] : p[1];
  const double dx = a[0] - b[0], dy = a[1] - b[1], l = std::hypot(dx, dy);
  return l > 0 ? std::array<double, 2>{dx / l, dy / l} : std::array<double, 2>{0.0, 0.0};
}

}  // namespace

std::vector<PagePolyline> chainStrokes(const std::vector<PagePolyline>& pieces, double cover, double join,
                                       double maxTurnDeg) {
  // 1. Keep what no earlier stroke covers.
  std::vector<PagePolyline> kept;
  SegmentGrid grid(std::max(cover, 1e-3));
  for (const PagePolyline& piece : pieces) {
    std::vector<PagePolyline> runs;
    PagePolyline run{{}, piece.depth};
    // A run reaches one point into the cover on either side, so that its
    // end lies within a step of the stroke that covers the rest and chains
    // onto it without a gap wider than the trace's own steps.
    const PagePoint* lastCovered = nullptr;
    for (const PagePoint& p : piece.points) {
      if (!grid.near(p, cover)) {
        if (run.points.empty() && lastCovered) run.points.push_back(*lastCovered);
        run.points.push_back(p);
        lastCovered = nullptr;
        continue;
      }
      if (!run.points.empty()) {
        run.points.push_back(p);
        if (run.points.size() >= 3) runs.push_back(run);
      }
      run.points.clear();
      lastCovered = &p;
    }
    if (run.points.size() >= 2) runs.push_back(run);
    for (const PagePolyline& r : runs) {
      const size_t m = r.points.size();
      std::vector<double> arc(m, 0.0);
      for (size_t k = 1; k < m; ++k)
        arc[k] = arc[k - 1] + std::hypot(r.points[k][0] - r.points[k - 1][0], r.points[k][1] - r.points[k - 1][1]);
      const SegmentGrid::End first{true, r.points.front(), outward(r.points, false)},
          last{true, r.points.back(), outward(r.points, true)};
      for (size_t k = 0; k + 1 < m; ++k) {
        const bool nearStart = arc[k] <= 2 * cover, nearEnd = arc[m - 1] - arc[k + 1] <= 2 * cover;
        grid.add(r.points[k], r.points[k + 1], nearStart ? first : SegmentGrid::End{},
                 nearEnd ? last : SegmentGrid::End{});
      }
      kept.push_back(r);
    }
  }
  // 2. Chain ends that meet: the closest agreeing pairs first.
  struct Pair { double d; size_t a, b; };  // endpoint ids: 2 * stroke + (end ? 1 : 0)
  std::vector<Pair> pairs;
  const double cosMax = std::cos(maxTurnDeg * M_PI / 180.0);
  std::unordered_map<long long, std::vector<size_t>> ends;
  auto cellOf = [&](const PagePoint& p) {
    return std::pair<long, long>{long(std::floor(p[0] / join)), long(std::floor(p[1] / join))};
  };
  auto endPoint = [&](size_t id) -> const PagePoint& {
    const auto& pts = kept[id / 2].points;
    return id % 2 ? pts.back() : pts.front();
  };
  for (size_t id = 0; id < 2 * kept.size(); ++id) {
    const auto c = cellOf(endPoint(id));
    ends[(static_cast<long long>(c.first) << 32) ^ static_cast<long long>(uint32_t(c.second))].push_back(id);
  }
  for (size_t id = 0; id < 2 * kept.size(); ++id) {
    const PagePoint& p = endPoint(id);
    const auto c = cellOf(p);
    const auto out = outward(kept[id / 2].points, id % 2);
    for (long x = c.first - 1; x <= c.first + 1; ++x)
      for (long y = c.second - 1; y <= c.second + 1; ++y) {
        auto it = ends.find((static_cast<long long>(x) << 32) ^ static_cast<long long>(uint32_t(y)));
        if (it == ends.end()) continue;
        for (size_t other : it->second) {
          if (other <= id || other / 2 == id / 2) continue;
          const PagePoint& q = endPoint(other);
          const double d = std::hypot(q[0] - p[0], q[1] - p[1]);
          if (d > join) continue;
          // Leaving one stroke the way the other comes in.
          const auto in = outward(kept[other / 2].points, other % 2);
          if (-(out[0] * in[0] + out[1] * in[1]) < cosMax) continue;
          pairs.push_back({d, id, other});
        }
      }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.d != y.d ? x.d < y.d : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  std::vector<long> partner(2 * kept.size(), -1);
  // Union-find over strokes, so a join never closes a chain onto itself twice.
  std::vector<size_t> root(kept.size());
  for (size_t k = 0; k < root.size(); ++k) root[k] = k;
  auto find = [&](size_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  for (const Pair& pr : pairs) {
    if (partner[pr.a] >= 0 || partner[pr.b] >= 0) continue;
    const size_t ra = find(pr.a / 2), rb = find(pr.b / 2);
    partner[pr.a] = long(pr.b);
    partner[pr.b] = long(pr.a);
    if (ra != rb) root[ra] = rb;  // same root: the join closes a loop
  }
  // 3. Walk each chain from a free end (or anywhere on a loop).
  std::vector<uint8_t> used(kept.size(), 0);
  std::vector<PagePolyline> out;
  auto walk = [&](size_t stroke, bool fromEnd) {
    PagePolyline line{{}, 0.0f};
    double depth = 0;
    size_t n = 0;
    size_t s = stroke;
    bool reversed = fromEnd;  // entering at its end: traverse it backwards
    for (;;) {
      used[s] = 1;
      const auto& pts = kept[s].points;
      if (reversed) line.points.insert(line.points.end(), pts.rbegin(), pts.rend());
      else line.points.insert(line.points.end(), pts.begin(), pts.end());
      depth += kept[s].depth;
      ++n;
      const size_t exitEnd = 2 * s + (reversed ? 0 : 1);
      const long next = partner[exitEnd];
      if (next < 0 || used[size_t(next) / 2]) {
        if (next >= 0 && size_t(next) / 2 == stroke) line.points.push_back(line.points.front());  // a loop
        break;
      }
      s = size_t(next) / 2;
      reversed = size_t(next) % 2 == 1;
    }
    line.depth = float(depth / double(n));
    out.push_back(std::move(line));
  };
  for (size_t k = 0; k < kept.size(); ++k)
    if (!used[k] && (partner[2 * k] < 0 || partner[2 * k + 1] < 0)) walk(k, partner[2 * k] >= 0);
  for (size_t k = 0; k < kept.size(); ++k)
    if (!used[k]) walk(k, false);
  // 4. A short run kept past the end of a stroke that later pieces carried
  // on along the same line now lies on the chain: drop any chain that a
  // longer one covers all along (longest first, ties in chain order).
  std::vector<size_t> byLength(out.size());
  std::vector<double> length(out.size(), 0.0);
  for (size_t k = 0; k < out.size(); ++k) {
    byLength[k] = k;
    const auto& pts = out[k].points;
    for (size_t i = 1; i < pts.size(); ++i) length[k] += std::hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]);
  }
  std::stable_sort(byLength.begin(), byLength.end(), [&](size_t a, size_t b) { return length[a] > length[b]; });
  SegmentGrid chains(std::max(cover, 1e-3));
  std::vector<uint8_t> drop(out.size(), 0);
  for (size_t k : byLength) {
    const auto& pts = out[k].points;
    drop[k] = std::all_of(pts.begin(), pts.end(), [&](const PagePoint& p) { return chains.near(p, cover); });
    if (drop[k]) continue;
    for (size_t i = 0; i + 1 < pts.size(); ++i) chains.add(pts[i], pts[i + 1], {}, {});
  }
  std::vector<PagePolyline> shown;
  for (size_t k = 0; k < out.size(); ++k)
    if (!drop[k]) shown.push_back(std::move(out[k]));
  return shown;
}

}  // namespace vf
