// `volumeflies info`'s label listing: rows built from labelStatistics and
// the names and colours of the file's segment metadata or a colour table.
#include "info_labels.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "volume/label_table.h"

namespace vf::cli {

namespace {

std::string hexColour(const Colour& c) {
  auto byte = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return text;
}

// Names and colours from the colour table win over the file's own metadata.
void addNames(std::map<int64_t, LabelRow>& rows, const LabelTable& table, int layer, bool addMissing) {
  for (const LabelInfo& l : table.labels) {
    if (l.layer != layer) continue;
    auto it = rows.find(l.value);
    if (it == rows.end()) {
      if (!addMissing) continue;
      it = rows.emplace(l.value, LabelRow{}).first;
      it->second.value = it->second.stats.value = l.value;
    }
    if (!l.name.empty()) it->second.name = l.name;
    if (l.hasColour) { it->second.colour = l.colour; it->second.hasColour = true; }
  }
}

}  // namespace

std::vector<LabelRow> infoLabelRows(const VoxelData& v, bool asLabels, const std::string& labelsFile,
                                    int layer, const ResourceLimits& limits) {
  const bool segments = hasSegmentMetadata(v.metadata);
  if (!segments && !asLabels && labelsFile.empty()) return {};
  // Read the table first: a malformed one fails before the pass over the voxels.
  LabelTable fromFile = labelsFile.empty() ? LabelTable{} : readLabelTableFile(labelsFile, limits);
  LabelTable fromMetadata = segments ? labelTableFromMetadata(v.metadata, v.source) : LabelTable{};
  std::map<int64_t, LabelRow> rows;
  for (const LabelStats& s : labelStatistics(v, v.source)) {
    LabelRow& r = rows[s.value];
    r.value = s.value;
    r.stats = s;
  }
  const int chosen = std::max(layer, 0);
  // Named labels absent from the volume are listed too, with no voxels.
  addNames(rows, fromMetadata, chosen, true);
  addNames(rows, fromFile, 0, true);
  std::vector<LabelRow> out;
  for (auto& [value, r] : rows) {
    if (value == 0 && r.name.empty()) r.name = "(background)";
    out.push_back(r);
  }
  return out;
}

std::string labelRowsText(const std::vector<LabelRow>& rows) {
  size_t width = 12;
  for (const auto& r : rows) width = std::max(width, std::min<size_t>(r.name.size(), 40));
  const int w = static_cast<int>(width);
  std::string out = "\nlabels:\n";
  char line[512];
  std::snprintf(line, sizeof line, "%10s  %-*s %12s %12s  %s\n", "value", w, "name", "voxels", "mL",
                "bounding box mm (LPS x, y, z)");
  out += line;
  for (const auto& r : rows) {
    std::string box = "-";
    if (r.stats.voxels) {
      box.clear();
      for (int a = 0; a < 3; ++a) {
        char axis[64];
        std::snprintf(axis, sizeof axis, "%s%g..%g", a ? "  " : "", r.stats.lo[a], r.stats.hi[a]);
        box += axis;
      }
    }
    std::snprintf(line, sizeof line, "%10lld  %-*s %12llu %12.3f  %s\n", static_cast<long long>(r.value), w,
                  r.name.substr(0, 40).c_str(), static_cast<unsigned long long>(r.stats.voxels),
                  r.stats.millilitres, box.c_str());
    out += line;
  }
  return out;
}

Json labelRowsJson(const std::vector<LabelRow>& rows) {
  Json labels = Json::array();
  for (const auto& r : rows) {
    Json j;
    j["value"] = r.value;
    j["name"] = r.name;
    if (r.hasColour) j["colour"] = hexColour(r.colour);
    j["voxels"] = r.stats.voxels;
    j["millilitres"] = r.stats.millilitres;
    if (r.stats.voxels)
      j["bbox_mm"] = {{"lo", {r.stats.lo[0], r.stats.lo[1], r.stats.lo[2]}},
                      {"hi", {r.stats.hi[0], r.stats.hi[1], r.stats.hi[2]}}};
    else
      j["bbox_mm"] = nullptr;
    labels.push_back(j);
  }
  return labels;
}

}  // namespace vf::cli
