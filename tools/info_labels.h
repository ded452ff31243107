// The label listing of `volumeflies info` (docs/labels.md): per value of a
// label map its name and colour (from a .seg.nrrd's segment metadata or a
// --labels-file colour table), voxels, millilitres and LPS bounding box.
#pragma once
#include <string>
#include <vector>

#include "json_output.h"
#include "volume/label_table.h"

namespace vf::cli {

struct LabelRow {
  int64_t value = 0;
  std::string name;  // "(background)" for an unnamed 0, "" for other unnamed values
  Colour colour;
  bool hasColour = false;
  LabelStats stats;      // voxels 0 (and no box) for a named label absent from the volume
};

// The rows to list, or none when `v` has no segment metadata and neither
// `asLabels` (--labels) nor `labelsFile` asks for them. `layer` is the layer
// read from a layered .seg.nrrd (-1: none chosen, so 0). BadInput when `v`
// is not a label map or the colour table is malformed.
std::vector<LabelRow> infoLabelRows(const VoxelData& v, bool asLabels, const std::string& labelsFile,
                                    int layer, const ResourceLimits& limits);
std::string labelRowsText(const std::vector<LabelRow>& rows);
Json labelRowsJson(const std::vector<LabelRow>& rows);

}  // namespace vf::cli
