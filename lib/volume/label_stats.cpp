// Per-label statistics of a label map (voxels, millilitres, bounding box in
// patient LPS mm) and the check that a volume is a label map at all, both
// from one pass over the samples. Runs of equal values along x are counted
// at once, so a 512^3 segmentation costs a few hash look-ups per row.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "core/error.h"
#include "volume/label_table.h"

namespace vf {

namespace {

struct Extent {
  uint64_t voxels = 0;
  size_t lo[3] = {SIZE_MAX, SIZE_MAX, SIZE_MAX}, hi[3] = {0, 0, 0};
};

// Floats hold every integer up to 2^24 exactly and whole numbers far beyond;
// 2^53 keeps the conversion to int64 exact and defined.
constexpr double kLargestLabel = 9007199254740992.0;

std::string voxelText(size_t x, size_t y, size_t z) {
  return "(" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + ")";
}

// Every distinct value with its voxel count and index box. A label map's
// samples are whole numbers: integer files always, and float files only when
// every sample is whole (nibabel, and so TotalSegmentator's pipelines, often
// save label maps as float32), so float storage of whole numbers is accepted.
std::unordered_map<int64_t, Extent> scanLabels(const VoxelData& d, const std::string& where) {
  std::unordered_map<int64_t, Extent> labels;
  const size_t nx = d.dims[0], ny = d.dims[1], nz = d.dims[2];
  if (d.values.size() != d.voxelCount())
    internalError(where + ": label scan of " + std::to_string(d.values.size()) + " samples for " +
                  std::to_string(d.voxelCount()) + " voxels");
  const float* v = d.values.data();
  for (size_t z = 0; z < nz; ++z)
    for (size_t y = 0; y < ny; ++y) {
      const float* row = v + (z * ny + y) * nx;
      for (size_t x = 0; x < nx;) {
        const float value = row[x];
        size_t end = x + 1;
        while (end < nx && row[end] == value) ++end;
        const double dv = value;
        if (!(dv == std::floor(dv)) || std::abs(dv) > kLargestLabel) {
          char text[32];
          std::snprintf(text, sizeof text, "%.9g", dv);
          badInput(where, std::string("not a label map: ") + scalarName(d.type) + " sample " + text +
                              " at voxel " + voxelText(x, y, z) + " is not a whole number");
        }
        auto [it, added] = labels.try_emplace(static_cast<int64_t>(dv));
        if (added && labels.size() > kMaxLabelValues)
          badInput(where, "not a label map: more than " + std::to_string(kMaxLabelValues) +
                              " distinct values");
        Extent& e = it->second;
        e.voxels += end - x;
        const size_t at[3] = {x, y, z}, last[3] = {end - 1, y, z};
        for (int a = 0; a < 3; ++a) {
          e.lo[a] = std::min(e.lo[a], at[a]);
          e.hi[a] = std::max(e.hi[a], last[a]);
        }
        x = end;
      }
    }
  return labels;
}

}  // namespace

void checkLabelData(const VoxelData& data, const std::string& where) { scanLabels(data, where); }

std::vector<LabelStats> labelStatistics(const VoxelData& data, const std::string& where) {
  const auto labels = scanLabels(data, where);
  const Mat3d toLps = spaceToLps(data.space);
  const double voxelMl = data.spacing[0] * data.spacing[1] * data.spacing[2] / 1000.0;
  std::vector<LabelStats> out;
  out.reserve(labels.size());
  for (const auto& [value, e] : labels) {
    LabelStats s;
    s.value = value;
    s.voxels = e.voxels;
    s.millilitres = static_cast<double>(e.voxels) * voxelMl;
    // The box's eight corners through the index-to-world map, then to LPS;
    // with an oblique direction the LPS box holds all of them.
    for (int c = 0; c < 8; ++c) {
      Vec3d ijk;
      for (int a = 0; a < 3; ++a)
        ijk[a] = static_cast<double>((c >> a & 1) ? e.hi[a] : e.lo[a]) * data.spacing[a];
      const Vec3d p = toLps * (data.origin + data.direction * ijk);
      for (int a = 0; a < 3; ++a) {
        s.lo[a] = c ? std::min(s.lo[a], p[a]) : p[a];
        s.hi[a] = c ? std::max(s.hi[a], p[a]) : p[a];
      }
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const LabelStats& a, const LabelStats& b) { return a.value < b.value; });
  return out;
}

}  // namespace vf
