// One pen's paths for a pen plotter and the order that keeps pen-up travel
// short (output/plot_writer.h writes them; docs/plotter.md). The three
// steps are vpype's: linemerge (mergePaths), linesort and reloop
// (orderPaths). Units are whatever the caller's points are (millimetres in
// the plotter writer). Everything is deterministic: the searches depend
// only on the points and their order, and the improvement work is bounded
// by a count, never a clock.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "styles/drawing.h"

namespace vf {

struct PenPaths {
  // A polyline, a closed loop (its ring of vertices, drawn from its seam
  // round and back to it) or a pen tap (one point).
  struct Path {
    uint32_t first = 0, count = 0;
    float width = 0;
    bool closed = false;
    bool tap() const { return count == 1; }
  };
  std::vector<PagePoint> points;
  std::vector<Path> paths;

  void add(const PagePoint* p, size_t n, float width, bool closed = false);
  const PagePoint& at(const Path& p, size_t k) const { return points[p.first + k]; }
};

// How a path is drawn: from which vertex (a loop's seam) and which way.
struct PenVisit {
  uint32_t path = 0;
  uint32_t seam = 0;
  bool reversed = false;
};

// The paths with polylines of one width that meet end to end (within
// `tolerance`, either end) joined into one, reversing as needed; a chain
// whose ends meet becomes a closed loop. Taps are kept as they are. A
// spatial tree finds the ends, so the cost is O(n log n).
PenPaths mergePaths(const PenPaths& in, double tolerance);

// Every path once, from `home` back to it: greedy nearest neighbour over
// both ends of every polyline and every vertex of every loop, then 2-opt and
// single-path moves (with reversal) over each end's nearest ends until no
// move gains or `workPerPath` × paths steps are spent (250 per path lets the
// drawings measured converge: docs/plotter.md), then each loop's seam moved
// to its cheapest vertex.
std::vector<PenVisit> orderPaths(const PenPaths& p, const PagePoint& home, size_t workPerPath = 250);

// The paths in their own order and direction: the drawing order.
std::vector<PenVisit> paintOrder(const PenPaths& p);

// Where a visit puts the pen down and where it lifts it.
PagePoint entryPoint(const PenPaths& p, const PenVisit& v);
PagePoint exitPoint(const PenPaths& p, const PenVisit& v);
// The points the pen draws through, in order (a loop ends at its seam again).
void visitPoints(const PenPaths& p, const PenVisit& v, std::vector<PagePoint>& out);

// Pen-up travel from home through the visits and back; pen-down length of
// all the paths (a loop includes its closing segment).
double penUpLength(const PenPaths& p, const std::vector<PenVisit>& order, const PagePoint& home);
double penDownLength(const PenPaths& p);

}  // namespace vf
