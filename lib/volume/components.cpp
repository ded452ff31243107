// Connected-component labelling (components.h) in three passes over the
// voxels, with no recursion and no queue:
//  1. raster scan (x fastest): each voxel in range takes the provisional
//     label of its first labelled backward neighbour (3 of them for
//     6-connectivity, 13 for 26), merging the labels of the others in a
//     union-find whose root is always the smallest label of its set; labels
//     are handed out in scan order, so the root was given at the set's lowest
//     voxel index;
//  2. flatten the forest (in ascending order every parent is already a root),
//     number the roots densely, and count voxels and bounding boxes;
//  3. rank, filter, and write the final labels.
#include "volume/components.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/error.h"
#include "core/interrupt.h"

namespace vf {

namespace {

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

// Merges the sets of a and b; the smaller root wins. Returns the root.
uint32_t unite(std::vector<uint32_t>& parent, uint32_t a, uint32_t b) {
  a = findRoot(parent, a);
  b = findRoot(parent, b);
  if (a == b) return a;
  if (a > b) std::swap(a, b);
  parent[b] = a;
  return a;
}

struct Offset {
  int dx, dy, dz;
};

// The neighbours a raster scan has already visited.
std::vector<Offset> backwardNeighbours(int connectivity) {
  if (connectivity == 6) return {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  std::vector<Offset> out;
  for (int dz = -1; dz <= 0; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
        out.push_back({dx, dy, dz});
      }
  return out;  // 13
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string rangeText(double lo, double hi) { return number(lo) + ".." + number(hi); }

}  // namespace

ComponentResult labelComponents(const VoxelData& data, const ComponentOptions& opt) {
  const std::string& where = data.source;
  if (opt.connectivity != 6 && opt.connectivity != 26)
    badInput(where, "connectivity " + std::to_string(opt.connectivity) + " is not 6 or 26");
  if (std::isnan(opt.lo) || std::isnan(opt.hi) || opt.lo > opt.hi)
    badInput(where, "threshold range " + rangeText(opt.lo, opt.hi) + " is empty: the minimum is above the maximum");
  const size_t n = data.voxelCount();
  if (data.values.size() != n)
    internalError(where + ": labelComponents given " + std::to_string(data.values.size()) + " values for " +
                  std::to_string(n) + " voxels");
  const size_t nx = data.dims[0], ny = data.dims[1], nz = data.dims[2];
  auto inRange = [&](float v) { return v >= opt.lo && v <= opt.hi; };

  ComponentResult result;
  for (float v : data.values) result.inRange += inRange(v) ? 1 : 0;
  // Provisional labels (4 bytes a voxel), the output samples (4), and at most
  // one union-find entry per voxel in range.
  opt.limits.checkMemory("connected components of " + where,
                         8.0 * double(n) + 4.0 * double(result.inRange),
                         "threshold a smaller volume or raise --max-memory");
  if (result.inRange >= uint64_t(UINT32_MAX))
    badInput(where, "too many voxels in range for connected components");

  // Pass 1.
  std::vector<uint32_t> label(n, 0);
  std::vector<uint32_t> parent{0};  // label 0: background
  const std::vector<Offset> back = backwardNeighbours(opt.connectivity);
  std::vector<ptrdiff_t> step;
  for (const Offset& o : back) step.push_back(o.dx + ptrdiff_t(nx) * (o.dy + ptrdiff_t(ny) * o.dz));
  for (size_t z = 0; z < nz; ++z) {
    throwIfSignalled("labelling components");
    for (size_t y = 0; y < ny; ++y) {
      const size_t row = nx * (y + ny * z);
      for (size_t x = 0; x < nx; ++x) {
        const size_t i = row + x;
        if (!inRange(data.values[i])) continue;
        uint32_t l = 0;
        for (size_t k = 0; k < back.size(); ++k) {
          const Offset& o = back[k];
          if ((o.dx < 0 && x == 0) || (o.dx > 0 && x + 1 == nx) || (o.dy < 0 && y == 0) ||
              (o.dy > 0 && y + 1 == ny) || (o.dz < 0 && z == 0))
            continue;
          const uint32_t m = label[size_t(ptrdiff_t(i) + step[k])];
          if (m == 0) continue;
          l = l == 0 ? m : (l == m ? l : unite(parent, l, m));
        }
        if (l == 0) {
          l = uint32_t(parent.size());
          parent.push_back(l);
        }
        label[i] = l;
      }
    }
  }

  // Pass 2: roots numbered densely in order of their lowest voxel.
  uint32_t count = 0;
  for (size_t l = 1; l < parent.size(); ++l) parent[l] = parent[l] == l ? count++ : parent[parent[l]];
  result.found = count;
  opt.limits.checkMemory("statistics of " + std::to_string(count) + " components of " + where,
                         double(count) * double(sizeof(Component) + 2 * sizeof(uint32_t)),
                         "narrow the threshold range or raise --max-memory");
  std::vector<Component> stats(count);
  for (size_t z = 0, i = 0; z < nz; ++z)
    for (size_t y = 0; y < ny; ++y)
      for (size_t x = 0; x < nx; ++x, ++i) {
        if (!label[i]) continue;
        Component& c = stats[parent[label[i]]];
        const std::array<size_t, 3> p{x, y, z};
        if (c.voxels++ == 0) {
          c.firstVoxel = i;
          c.lo = c.hi = p;
        }
        for (int a = 0; a < 3; ++a) c.lo[a] = std::min(c.lo[a], p[a]), c.hi[a] = std::max(c.hi[a], p[a]);
      }

  // Pass 3.
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (stats[a].voxels != stats[b].voxels) return stats[a].voxels > stats[b].voxels;
    return stats[a].firstVoxel < stats[b].firstVoxel;
  });
  std::vector<uint32_t> finalLabel(count, 0);
  for (uint32_t c : order) {
    if (stats[c].voxels < opt.minVoxels) break;
    if (opt.maxComponents && result.components.size() == opt.maxComponents) break;
    if (result.components.size() == kMaxComponents)
      badInput(where, "more than " + std::to_string(kMaxComponents) + " components in " + rangeText(opt.lo, opt.hi) +
                          " (" + std::to_string(count) + " found): keep fewer with a component count or a minimum size");
    result.components.push_back(stats[c]);
    finalLabel[c] = uint32_t(result.components.size());
  }

  VoxelData& out = result.labels;
  out.copyGrid(data);
  out.source = data.source;
  out.type = ScalarType::UInt16;
  out.formatRange = integerRange(ScalarType::UInt16);
  allocateSamples(out.values, n, where, opt.limits);
  for (size_t i = 0; i < n; ++i) out.values[i] = label[i] ? float(finalLabel[parent[label[i]]]) : 0.0f;
  return result;
}

}  // namespace vf
