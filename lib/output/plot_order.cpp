#include "output/plot_order.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <utility>

#include "output/point_tree.h"

namespace vf {

namespace {

constexpr uint32_t kNone = PointTree::kNone;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A move must gain more than this (in the points' units) to be taken: float
// rounding never makes a move and its undoing both look like gains.
constexpr double kMinGain = 1e-6;
// Nearest ends each path end considers in the improvement (2-opt with
// neighbour lists): more finds a little more and costs proportionally.
constexpr size_t kNeighbours = 6;
// The longest stretch a 2-opt move reverses (the shorter side of the tour):
// longer ones are rare, gain little and would cost the most.
constexpr size_t kMaxWalk = 1000;

constexpr auto dist2 = &PointTree::dist2;
double dist(const PagePoint& a, const PagePoint& b) { return std::sqrt(dist2(a, b)); }

const PagePoint& firstPoint(const PenPaths& p, const PenPaths::Path& q) { return p.at(q, 0); }
const PagePoint& lastPoint(const PenPaths& p, const PenPaths::Path& q) { return p.at(q, q.count - 1); }

// One width's open polylines chained end to end: each chain grows from its
// first (lowest-index) polyline, at its tail and then at its head, by the
// nearest free end within the tolerance, until none is left or its ends meet.
struct Chains {
  struct Range {
    uint32_t seed, begin, end;  // seed: its first path, the lowest index in it
    bool closed;
  };
  std::vector<std::pair<uint32_t, bool>> parts;  // path, reversed
  std::vector<Range> ranges;
};

void chainOneWidth(const PenPaths& in, const std::vector<uint32_t>& ids, double tol2, Chains& out) {
  std::vector<PagePoint> ends;
  ends.reserve(2 * ids.size());
  for (uint32_t i : ids) {
    ends.push_back(firstPoint(in, in.paths[i]));
    ends.push_back(lastPoint(in, in.paths[i]));
  }
  PointTree tree(ends);
  std::vector<uint8_t> used(ids.size(), 0);
  auto take = [&](uint32_t g) {
    used[g] = 1;
    tree.remove(2 * g);
    tree.remove(2 * g + 1);
  };
  std::vector<std::pair<uint32_t, bool>> headward;
  for (uint32_t g = 0; g < ids.size(); ++g) {
    if (used[g]) continue;
    take(g);
    headward.clear();
    const uint32_t begin = uint32_t(out.parts.size());
    out.parts.push_back({ids[g], false});
    PagePoint head = ends[2 * g], tail = ends[2 * g + 1];
    size_t points = in.paths[ids[g]].count;
    auto closes = [&] { return points >= 3 && dist2(head, tail) <= tol2; };
    for (bool atTail : {true, false}) {
      while (!closes()) {
        const uint32_t t = tree.nearest(atTail ? tail : head, tol2);
        if (t == kNone) break;
        take(t / 2);
        points += in.paths[ids[t / 2]].count;
        // Joined at its start, a polyline added at the tail runs forward and
        // one added at the head runs backward; joined at its end, the reverse.
        const bool atStart = t % 2 == 0;
        (atTail ? tail : head) = ends[atStart ? t + 1 : t - 1];
        if (atTail) out.parts.push_back({ids[t / 2], !atStart});
        else headward.push_back({ids[t / 2], atStart});
      }
    }
    out.parts.insert(out.parts.begin() + begin, headward.rbegin(), headward.rend());
    out.ranges.push_back({ids[g], begin, uint32_t(out.parts.size()), closes()});
  }
}

}  // namespace

void PenPaths::add(const PagePoint* p, size_t n, float width, bool closed) {
  Path q;
  q.first = uint32_t(points.size());
  q.count = uint32_t(n);
  q.width = width;
  q.closed = closed && n > 1;
  points.insert(points.end(), p, p + n);
  paths.push_back(q);
}

PenPaths mergePaths(const PenPaths& in, double tolerance) {
  std::map<float, std::vector<uint32_t>> byWidth;
  for (uint32_t i = 0; i < in.paths.size(); ++i)
    if (!in.paths[i].tap() && !in.paths[i].closed) byWidth[in.paths[i].width].push_back(i);
  Chains chains;
  const double tol2 = tolerance >= 0 ? tolerance * tolerance : -1.0;
  for (const auto& [width, ids] : byWidth) chainOneWidth(in, ids, tol2, chains);
  // Each chain where its first path was, so the output keeps the input
  // order of the chains' first members whatever the widths.
  std::vector<uint32_t> chainAt(in.paths.size(), kNone);
  for (uint32_t c = 0; c < chains.ranges.size(); ++c) chainAt[chains.ranges[c].seed] = c;
  PenPaths out;
  out.points.reserve(in.points.size());
  out.paths.reserve(in.paths.size());
  std::vector<PagePoint> pts;
  for (uint32_t i = 0; i < in.paths.size(); ++i) {
    const auto& q = in.paths[i];
    if (q.tap() || q.closed) {
      out.add(&in.at(q, 0), q.count, q.width, q.closed);
      continue;
    }
    if (chainAt[i] == kNone) continue;  // a member of an earlier chain
    const Chains::Range& c = chains.ranges[chainAt[i]];
    pts.clear();
    for (uint32_t k = c.begin; k < c.end; ++k) {
      const auto& [j, reversed] = chains.parts[k];
      const auto& part = in.paths[j];
      for (uint32_t v = 0; v < part.count; ++v) {
        const PagePoint& pt = in.at(part, reversed ? part.count - 1 - v : v);
        if (v == 0 && !pts.empty() && pts.back() == pt) continue;  // the shared end once
        pts.push_back(pt);
      }
    }
    if (c.closed && pts.size() > 1 && pts.back() == pts.front()) pts.pop_back();
    out.add(pts.data(), pts.size(), q.width, c.closed && pts.size() > 1);
  }
  return out;
}

PagePoint entryPoint(const PenPaths& p, const PenVisit& v) {
  const auto& q = p.paths[v.path];
  if (q.closed) return p.at(q, v.seam);
  return v.reversed ? lastPoint(p, q) : firstPoint(p, q);
}

PagePoint exitPoint(const PenPaths& p, const PenVisit& v) {
  const auto& q = p.paths[v.path];
  if (q.closed) return p.at(q, v.seam);
  return v.reversed ? firstPoint(p, q) : lastPoint(p, q);
}

void visitPoints(const PenPaths& p, const PenVisit& v, std::vector<PagePoint>& out) {
  out.clear();
  const auto& q = p.paths[v.path];
  if (q.closed) {
    for (uint32_t k = 0; k <= q.count; ++k) {
      const uint32_t step = k % q.count;
      out.push_back(p.at(q, (v.seam + (v.reversed ? q.count - step : step)) % q.count));
    }
    return;
  }
  for (uint32_t k = 0; k < q.count; ++k) out.push_back(p.at(q, v.reversed ? q.count - 1 - k : k));
}

std::vector<PenVisit> paintOrder(const PenPaths& p) {
  std::vector<PenVisit> order(p.paths.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i].path = i;
  return order;
}

double penUpLength(const PenPaths& p, const std::vector<PenVisit>& order, const PagePoint& home) {
  double up = 0;
  PagePoint pen = home;
  for (const PenVisit& v : order) {
    up += dist(pen, entryPoint(p, v));
    pen = exitPoint(p, v);
  }
  return up + dist(pen, home);
}

double penDownLength(const PenPaths& p) {
  double down = 0;
  for (const auto& q : p.paths) {
    for (uint32_t k = 1; k < q.count; ++k) down += dist(p.at(q, k - 1), p.at(q, k));
    if (q.closed) down += dist(lastPoint(p, q), firstPoint(p, q));
  }
  return down;
}

namespace {

// Greedy nearest neighbour from home: the candidates are both ends of every
// polyline (entering at its end draws it reversed), every vertex of every
// loop (the vertex nearest the pen is its seam) and every tap.
std::vector<PenVisit> nearestNeighbour(const PenPaths& p, const PagePoint& home) {
  std::vector<PagePoint> pts;
  std::vector<uint32_t> owner, vertex, firstCandidate;
  for (uint32_t i = 0; i < p.paths.size(); ++i) {
    const auto& q = p.paths[i];
    firstCandidate.push_back(uint32_t(pts.size()));
    const uint32_t n = q.closed ? q.count : q.tap() ? 1 : 2;
    for (uint32_t k = 0; k < n; ++k) {
      const uint32_t v = q.closed ? k : k * (q.count - 1);
      pts.push_back(p.at(q, v));
      owner.push_back(i);
      vertex.push_back(v);
    }
  }
  firstCandidate.push_back(uint32_t(pts.size()));
  PointTree tree(pts);
  std::vector<PenVisit> tour;
  tour.reserve(p.paths.size());
  PagePoint pen = home;
  for (size_t step = 0; step < p.paths.size(); ++step) {
    const uint32_t c = tree.nearest(pen);
    const uint32_t i = owner[c];
    for (uint32_t k = firstCandidate[i]; k < firstCandidate[i + 1]; ++k) tree.remove(k);
    PenVisit v{i, 0, false};
    if (p.paths[i].closed) v.seam = vertex[c];
    else v.reversed = vertex[c] != 0;
    tour.push_back(v);
    pen = exitPoint(p, v);
  }
  return tour;
}

// The tour being improved, as a doubly linked cycle through home (node n):
// moving a path is then O(1), and since pen-up travel is the same either
// way round, reversing the stretch between two edges can reverse whichever
// side of the cycle is shorter. Each node caches where its visit starts
// (in) and ends (out); drawing a path the other way swaps them.
class Tour {
 public:
  Tour(const PenPaths& p, const PagePoint& home, const std::vector<PenVisit>& visits)
      : home_(uint32_t(visits.size())), next_(visits.size() + 1), prev_(visits.size() + 1),
        in_(visits.size() + 1, home), out_(visits.size() + 1, home), visits_(visits.size() + 1) {
    uint32_t last = home_;
    for (const PenVisit& v : visits) {
      visits_[v.path] = v;
      in_[v.path] = entryPoint(p, v);
      out_[v.path] = exitPoint(p, v);
      link(last, v.path);
      last = v.path;
    }
    link(last, home_);
  }
  uint32_t home() const { return home_; }
  uint32_t next(uint32_t u) const { return next_[u]; }
  uint32_t prev(uint32_t u) const { return prev_[u]; }
  bool reversed(uint32_t u) const { return visits_[u].reversed; }
  const PenVisit& visit(uint32_t u) const { return visits_[u]; }
  const PagePoint& in(uint32_t u) const { return in_[u]; }
  const PagePoint& out(uint32_t u) const { return out_[u]; }

  // 2-opt on the edges leaving u and w (u != w): they become out(u)–out(w)
  // and in(next u)–in(next w), the stretch between drawn backwards.
  double twoOptGain(uint32_t u, uint32_t w) const {
    const uint32_t nu = next_[u], nw = next_[w];
    return dist(out_[u], in_[nu]) + dist(out_[w], in_[nw]) - dist(out_[u], out_[w]) - dist(in_[nu], in_[nw]);
  }
  // Applies it, walking no more than maxWalk nodes to find the shorter
  // side; returns the nodes walked and whether it was applied.
  std::pair<size_t, bool> twoOpt(uint32_t u, uint32_t w, size_t maxWalk) {
    // next u .. w and next w .. u are the two sides: step along both at once.
    uint32_t x = next_[u], y = next_[w];
    for (size_t steps = 1; steps <= maxWalk; ++steps, x = next_[x], y = next_[y]) {
      if (x == w) return {steps + reverse(next_[u], w), true};
      if (y == u) return {steps + reverse(next_[w], u), true};
    }
    return {maxWalk, false};
  }

  // Moving path q (not home) into the edge leaving u (q is neither end of
  // it), drawn the other way when `flip`.
  double moveGain(uint32_t q, uint32_t u, bool flip) const {
    const uint32_t pq = prev_[q], nq = next_[q], nu = next_[u];
    const PagePoint& a = flip ? out_[q] : in_[q];
    const PagePoint& b = flip ? in_[q] : out_[q];
    return dist(out_[pq], in_[q]) + dist(out_[q], in_[nq]) - dist(out_[pq], in_[nq]) + dist(out_[u], in_[nu]) -
           dist(out_[u], a) - dist(b, in_[nu]);
  }
  void move(uint32_t q, uint32_t u, bool flip) {
    link(prev_[q], next_[q]);
    if (flip) turn(q);
    const uint32_t nu = next_[u];
    link(u, q);
    link(q, nu);
  }

  std::vector<PenVisit> visits() const {
    std::vector<PenVisit> out;
    out.reserve(visits_.size() - 1);
    for (uint32_t u = next_[home_]; u != home_; u = next_[u]) out.push_back(visits_[u]);
    return out;
  }

 private:
  uint32_t home_;
  std::vector<uint32_t> next_, prev_;
  std::vector<PagePoint> in_, out_;
  std::vector<PenVisit> visits_;

  void link(uint32_t a, uint32_t b) {
    next_[a] = b;
    prev_[b] = a;
  }
  void turn(uint32_t u) {
    visits_[u].reversed = !visits_[u].reversed;
    std::swap(in_[u], out_[u]);
  }
  // Reverses the stretch s .. t (following next); returns its length.
  size_t reverse(uint32_t s, uint32_t t) {
    const uint32_t before = prev_[s], after = next_[t];
    size_t n = 0;
    for (uint32_t x = s;; ++n) {
      const uint32_t nx = next_[x];
      std::swap(next_[x], prev_[x]);
      turn(x);
      if (x == t) break;
      x = nx;
    }
    link(before, t);
    link(s, after);
    return n + 1;
  }
};

// 2-opt and single-path moves driven by neighbour lists (each path end's
// nearest ends of other paths) with a queue of paths to look at again when
// a move changes their edges. A path's ends are its terminals: 2i (its
// first point; a tap's or a loop's one point) and 2i+1 (a polyline's last).
class Improver {
 public:
  Improver(const PenPaths& p, Tour& tour) : p_(p), tour_(tour), nb_(2 * p.paths.size() * kNeighbours, kNone) {
    std::vector<PagePoint> pts;
    std::vector<uint32_t> terminal;
    for (uint32_t i = 0; i < p.paths.size(); ++i) {
      for (uint32_t end = 0; end < (open(i) ? 2u : 1u); ++end) {
        pts.push_back(terminalPoint(2 * i + end));
        terminal.push_back(2 * i + end);
      }
    }
    const PointTree tree(pts);
    std::vector<std::pair<double, uint32_t>> near;
    for (size_t c = 0; c < pts.size(); ++c) {
      const uint32_t self = terminal[c] / 2;
      tree.nearestK(pts[c], kNeighbours, [&](uint32_t id) { return terminal[id] / 2 != self; }, near);
      for (size_t k = 0; k < near.size(); ++k) nb_[terminal[c] * kNeighbours + k] = terminal[near[k].second];
    }
  }

  void run(size_t budget) {
    std::deque<uint32_t> queue;
    std::vector<uint8_t> queued(p_.paths.size(), 1);
    for (uint32_t u = tour_.next(tour_.home()); u != tour_.home(); u = tour_.next(u)) queue.push_back(u);
    size_t work = 0;
    while (!queue.empty() && work < budget) {
      const uint32_t a = queue.front();
      queue.pop_front();
      queued[a] = 0;
      work += improveAt(a, [&](uint32_t q) {
        if (q != tour_.home() && !queued[q]) queued[q] = 1, queue.push_back(q);
      });
    }
  }

 private:
  const PenPaths& p_;
  Tour& tour_;
  std::vector<uint32_t> nb_;

  bool open(uint32_t i) const { return !p_.paths[i].tap() && !p_.paths[i].closed; }
  // Loops keep their seams while the order improves.
  PagePoint terminalPoint(uint32_t t) const {
    const uint32_t i = t / 2;
    if (!open(i)) return entryPoint(p_, tour_.visit(i));
    return t % 2 ? lastPoint(p_, p_.paths[i]) : firstPoint(p_, p_.paths[i]);
  }
  // Whether terminal t is where its path's visit now starts or ends.
  bool isEntry(uint32_t t) const { return !open(t / 2) || (t % 2 == 1) == tour_.reversed(t / 2); }
  bool isExit(uint32_t t) const { return !open(t / 2) || (t % 2 == 1) != tour_.reversed(t / 2); }
  uint32_t terminalOf(uint32_t i, bool exit) const {
    return open(i) && exit != tour_.reversed(i) ? 2 * i + 1 : 2 * i;
  }

  struct Move {
    double gain = kMinGain;
    bool twoOpt = false;
    uint32_t a = 0, b = 0;  // 2-opt: the edges leaving a and b; a move: path a into the edge leaving b
    bool flip = false;
  };

  // Looks for the best move at path a's two edges and applies it, queueing
  // the paths whose edges change. Returns the work spent.
  template <class Queue>
  size_t improveAt(uint32_t a, Queue&& push) {
    size_t work = 1;
    Move best;
    const uint32_t home = tour_.home();
    auto twoOpt = [&](uint32_t u, uint32_t w) {
      if (u == w) return;
      const double g = tour_.twoOptGain(u, w);
      if (g > best.gain) best = {g, true, u, w, false};
    };
    auto move = [&](uint32_t q, uint32_t u, bool flip) {
      if (q == home || q == u || q == tour_.next(u)) return;
      const double g = tour_.moveGain(q, u, flip);
      if (g > best.gain) best = {g, false, q, u, flip};
    };
    twoOpt(tour_.prev(a), a);  // a drawn the other way
    for (bool exitSide : {true, false}) {
      const PagePoint here = exitSide ? tour_.out(a) : tour_.in(a);
      const double current = exitSide ? dist(here, tour_.in(tour_.next(a))) : dist(tour_.out(tour_.prev(a)), here);
      const uint32_t* list = &nb_[terminalOf(a, exitSide) * kNeighbours];
      for (size_t k = 0; k < kNeighbours && list[k] != kNone; ++k, ++work) {
        const uint32_t t = list[k], q = t / 2;
        if (dist(here, terminalPoint(t)) >= current) break;
        if (exitSide) {
          // a's end meets q's end: 2-opt, or q turned round after a;
          // meets q's start: q after a, or a before q.
          if (isExit(t)) twoOpt(a, q), move(q, a, true);
          if (isEntry(t)) move(q, a, false), move(a, tour_.prev(q), false);
        } else {
          if (isEntry(t)) twoOpt(tour_.prev(a), tour_.prev(q)), move(q, tour_.prev(a), true);
          if (isExit(t)) move(q, tour_.prev(a), false), move(a, q, false);
        }
      }
    }
    if (best.gain <= kMinGain) return work;
    if (best.twoOpt) {
      const uint32_t ends[4] = {best.a, tour_.next(best.a), best.b, tour_.next(best.b)};
      const auto [walked, applied] = tour_.twoOpt(best.a, best.b, kMaxWalk);
      work += walked;
      if (applied)
        for (uint32_t u : ends) push(u);
    } else {
      const uint32_t ends[5] = {tour_.prev(best.a), tour_.next(best.a), best.a, best.b, tour_.next(best.b)};
      tour_.move(best.a, best.b, best.flip);
      for (uint32_t u : ends) push(u);
    }
    return work;
  }
};

// Each loop's seam moved to the vertex that makes its pen-up travel in and
// out shortest (vpype's reloop, with the neighbours fixed).
void reloop(const PenPaths& p, const PagePoint& home, std::vector<PenVisit>& tour) {
  PagePoint pen = home;
  for (size_t k = 0; k < tour.size(); ++k) {
    PenVisit& v = tour[k];
    const auto& q = p.paths[v.path];
    if (q.closed) {
      const PagePoint next = k + 1 < tour.size() ? entryPoint(p, tour[k + 1]) : home;
      double best = kInf;
      for (uint32_t s = 0; s < q.count; ++s) {
        const double c = dist(pen, p.at(q, s)) + dist(p.at(q, s), next);
        if (c < best) best = c, v.seam = s;
      }
    }
    pen = exitPoint(p, v);
  }
}

}  // namespace

std::vector<PenVisit> orderPaths(const PenPaths& p, const PagePoint& home, size_t workPerPath) {
  Tour tour(p, home, nearestNeighbour(p, home));
  if (workPerPath > 0 && p.paths.size() > 1) Improver(p, tour).run(workPerPath * p.paths.size());
  std::vector<PenVisit> visits = tour.visits();
  reloop(p, home, visits);
  return visits;
}

}  // namespace vf
