// Nearest-point queries for the pen plotter's ordering
// (output/plot_order.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "styles/drawing.h"

namespace vf {

// A 2-d tree over fixed points that can forget them: the nearest remaining
// points to a query. Of points equally near, the one found first wins: the
// search only prunes what cannot be nearer, so a cluster of coincident
// points costs one leaf, not a scan of the cluster, and the answer depends
// only on the points, the query and what was forgotten. The tree is implicit (the node of the
// range [lo, hi) is its middle element, and ranges of at most kLeaf points
// are leaves scanned whole) and every node keeps its bounding box and how
// many points remain below it, so forgotten regions cost nothing: the
// greedy tour's late searches do not wade through the points already
// taken, as a grid's would.
class PointTree {
 public:
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  static double dist2(const PagePoint& a, const PagePoint& b) {
    const double dx = double(a[0]) - double(b[0]), dy = double(a[1]) - double(b[1]);
    return dx * dx + dy * dy;
  }

  explicit PointTree(const std::vector<PagePoint>& pts) : items_(pts.size()), node_(pts.size()), where_(pts.size()) {
    for (size_t i = 0; i < pts.size(); ++i) items_[i] = {pts[i], uint32_t(i), 0};
    build(0, items_.size());
    for (size_t k = 0; k < items_.size(); ++k) where_[items_[k].id] = uint32_t(k);
  }

  void remove(uint32_t id) {
    const size_t at = where_[id];
    if (items_[at].dead) return;
    items_[at].dead = 1;
    for (size_t lo = 0, hi = items_.size(); lo < hi;) {
      const size_t mid = (lo + hi) / 2;
      --node_[mid].alive;
      if (at == mid || hi - lo <= kLeaf) break;
      if (at < mid) hi = mid;
      else lo = mid + 1;
    }
  }

  // The nearest remaining point within sqrt(limit2) of p (inclusive), or kNone.
  uint32_t nearest(const PagePoint& p, double limit2 = std::numeric_limits<double>::infinity()) const {
    struct One {
      double d2;
      uint32_t id = kNone;
      double bound() const { return d2; }
      void offer(double d, uint32_t i) {
        if (d < d2) d2 = d, id = i;
      }
    } best{std::nextafter(limit2, std::numeric_limits<double>::infinity())};
    search(0, items_.size(), p, best);
    return best.id;
  }

  // The k nearest remaining points that keep(id) accepts, nearest first.
  template <class Keep>
  void nearestK(const PagePoint& p, size_t k, const Keep& keep, std::vector<std::pair<double, uint32_t>>& out) const {
    struct Few {
      size_t k;
      const Keep& keep;
      std::vector<std::pair<double, uint32_t>>& list;
      double bound() const { return list.size() < k ? std::numeric_limits<double>::infinity() : list.back().first; }
      void offer(double d, uint32_t i) {
        if (!(d < bound()) || !keep(i)) return;
        if (list.size() == k) list.pop_back();
        const std::pair<double, uint32_t> e{d, i};
        list.insert(std::upper_bound(list.begin(), list.end(), e,
                                     [](const auto& x, const auto& y) { return x.first < y.first; }), e);
      }
    } few{k, keep, out};
    out.clear();
    search(0, items_.size(), p, few);
  }

 private:
  static constexpr size_t kLeaf = 8;
  struct Item {
    PagePoint p;
    uint32_t id;
    uint32_t dead;
  };
  struct Node {
    std::array<float, 4> box;
    uint32_t alive;
    uint32_t axis;
  };
  std::vector<Item> items_;  // in tree order
  std::vector<Node> node_;   // by the node's middle position
  std::vector<uint32_t> where_;

  void build(size_t lo, size_t hi) {
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      Node& n = node_[mid];
      n.alive = uint32_t(hi - lo);
      if (hi - lo <= kLeaf) return;
      n.box = {items_[lo].p[0], items_[lo].p[1], items_[lo].p[0], items_[lo].p[1]};
      for (size_t k = lo; k < hi; ++k) {
        const PagePoint& q = items_[k].p;
        n.box = {std::min(n.box[0], q[0]), std::min(n.box[1], q[1]), std::max(n.box[2], q[0]),
                 std::max(n.box[3], q[1])};
      }
      const uint32_t a = n.box[2] - n.box[0] >= n.box[3] - n.box[1] ? 0 : 1;
      n.axis = a;
      // (coordinate, id) is a total order, so the tree is the same whatever
      // nth_element does with equal keys.
      std::nth_element(items_.begin() + long(lo), items_.begin() + long(mid), items_.begin() + long(hi),
                       [a](const Item& x, const Item& y) {
                         return x.p[a] < y.p[a] || (x.p[a] == y.p[a] && x.id < y.id);
                       });
      build(lo, mid);
      lo = mid + 1;
    }
  }

  static double boxDist2(const std::array<float, 4>& b, const PagePoint& p) {
    const double dx = std::max({0.0, double(b[0]) - p[0], double(p[0]) - b[2]});
    const double dy = std::max({0.0, double(b[1]) - p[1], double(p[1]) - b[3]});
    return dx * dx + dy * dy;
  }

  template <class Visitor>
  void search(size_t lo, size_t hi, const PagePoint& p, Visitor& v) const {
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      const Node& n = node_[mid];
      if (!n.alive) return;
      if (hi - lo <= kLeaf) {
        for (size_t k = lo; k < hi; ++k)
          if (!items_[k].dead) v.offer(dist2(p, items_[k].p), items_[k].id);
        return;
      }
      if (!(boxDist2(n.box, p) < v.bound())) return;
      const Item& m = items_[mid];
      if (!m.dead) v.offer(dist2(p, m.p), m.id);
      if (p[n.axis] < m.p[n.axis]) {
        search(lo, mid, p, v);
        lo = mid + 1;
      } else {
        search(mid + 1, hi, p, v);
        hi = mid;
      }
    }
  }
};

}  // namespace vf
