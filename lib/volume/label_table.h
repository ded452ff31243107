// Label maps (segmentations) and what their values mean: the names and
// colours of 3D Slicer's .seg.nrrd metadata or of a colour table beside a
// NIfTI label map (3D Slicer's colour table, ITK-SNAP's label description
// file), and per label value the voxels, volume and bounding box
// (docs/labels.md).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/colour.h"
#include "core/geometry.h"
#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

struct LabelInfo {
  int64_t value = 0;
  std::string name;
  Colour colour;
  bool hasColour = false;
  int layer = 0;  // label layer of a layered .seg.nrrd; 0 elsewhere
};

struct LabelTable {
  std::vector<LabelInfo> labels;  // in file order
  // The label of `value` in `layer`, or nullptr (a linear search: index the
  // table for many lookups).
  const LabelInfo* byValue(int64_t v, int layer = 0) const;
  // Exact name first, then ignoring ASCII case; nullptr when neither matches.
  const LabelInfo* byName(const std::string& name) const;
  // "a, b, c" (the first 20, then "and N more"), for messages.
  std::string knownNames() const;
};

// True when `metadata` holds 3D Slicer segment keys (SegmentN_...).
bool hasSegmentMetadata(const std::map<std::string, std::string>& metadata);
// 3D Slicer .seg.nrrd metadata: SegmentN_Name (else SegmentN_ID),
// SegmentN_Color ("r g b", 0..1), SegmentN_LabelValue (default 1) and
// SegmentN_Layer (default 0; N itself in files without LabelValue, the old
// one-segment-per-layer form), segments in order of N. Malformed values are
// BadInput naming `file` and the key.
LabelTable labelTableFromMetadata(const std::map<std::string, std::string>& metadata,
                                  const std::string& file);
// A colour table beside a label map, its format detected per file: 3D
// Slicer's colour table (lines "value name r g b a", 0..255) or ITK-SNAP's
// label description file (lines `IDX -R- -G- -B- -A-- VIS MSH "LABEL"`, A
// 0..1); '#' starts a comment line in both. A malformed line, or a value
// given twice, is BadInput "FILE:LINE: problem".
LabelTable readLabelTableFile(const std::string& path, const ResourceLimits& limits);

// One distinct value of a label map.
struct LabelStats {
  int64_t value = 0;
  uint64_t voxels = 0;
  double millilitres = 0;  // voxels x the voxel volume (spacing in mm) / 1000
  Vec3d lo, hi;            // bounding box of the voxel centres, patient LPS mm
};
// Per distinct value in ascending order, in one pass over the samples;
// refuses what checkLabelData refuses.
std::vector<LabelStats> labelStatistics(const VoxelData& data, const std::string& where);
// BadInput (one line naming `where`, the file or scene key) unless `data` is
// a label map: whole-number samples, at most 65,536 distinct values.
void checkLabelData(const VoxelData& data, const std::string& where);

// The most distinct values a label map may hold.
constexpr size_t kMaxLabelValues = 65536;

}  // namespace vf
