// Label names and colours: the lookups, 3D Slicer's segment metadata, and
// the two colour-table formats read beside a NIfTI label map. Statistics
// over the voxels are in label_stats.cpp.
#include "volume/label_table.h"

#include <charconv>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

namespace vf {

const LabelInfo* LabelTable::byValue(int64_t v, int layer) const {
  for (const auto& l : labels)
    if (l.value == v && l.layer == layer) return &l;
  return nullptr;
}

const LabelInfo* LabelTable::byName(const std::string& name) const {
  for (const auto& l : labels)
    if (l.name == name) return &l;
  const std::string wanted = lower(name);
  for (const auto& l : labels)
    if (lower(l.name) == wanted) return &l;
  return nullptr;
}

std::string LabelTable::knownNames() const {
  std::string out;
  const size_t shown = std::min<size_t>(labels.size(), 20);
  for (size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + labels[i].name;
  if (labels.size() > shown) out += " and " + std::to_string(labels.size() - shown) + " more";
  return out;
}

namespace {

bool parseInt64(std::string_view s, int64_t& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && b != e;
}

bool parseNumber(std::string_view s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && b != e && std::isfinite(out);
}

// "Segment12_Name" -> 12 and "Name"; false for other keys ("Segmentation_...").
bool splitSegmentKey(const std::string& key, int64_t& index, std::string& field) {
  if (!startsWith(key, "Segment")) return false;
  const size_t underscore = key.find('_', 7);
  if (underscore == std::string::npos || underscore == 7 || underscore > 16) return false;
  if (!parseInt64(std::string_view(key).substr(7, underscore - 7), index) || index < 0) return false;
  field = key.substr(underscore + 1);
  return !field.empty();
}

}  // namespace

bool hasSegmentMetadata(const std::map<std::string, std::string>& metadata) {
  int64_t index = 0;
  std::string field;
  for (const auto& [key, value] : metadata)
    if (splitSegmentKey(key, index, field)) return true;
  return false;
}

LabelTable labelTableFromMetadata(const std::map<std::string, std::string>& metadata,
                                  const std::string& file) {
  std::map<int64_t, std::map<std::string, std::string>> segments;
  int64_t index = 0;
  std::string field;
  for (const auto& [key, value] : metadata)
    if (splitSegmentKey(key, index, field)) segments[index][field] = trim(value);
  LabelTable table;
  for (const auto& segment : segments) {
    // Named, not a structured binding: lambdas may not capture those before C++20.
    const int64_t n = segment.first;
    const std::map<std::string, std::string>& fields = segment.second;
    const std::string prefix = "Segment" + std::to_string(n) + "_";
    auto get = [&](const char* name) -> const std::string* {
      auto it = fields.find(name);
      return it == fields.end() ? nullptr : &it->second;
    };
    auto bad = [&](const char* name, const std::string& value, const std::string& expected) {
      badInput(file, prefix + name + " " + quoteText(value, '"') + " is not " + expected);
    };
    LabelInfo info;
    if (const std::string* name = get("Name")) info.name = *name;
    else if (const std::string* id = get("ID")) info.name = *id;
    // Files without LabelValue are the old form: each segment its own layer, value 1.
    const std::string* value = get("LabelValue");
    info.value = 1;
    if (value && !parseInt64(*value, info.value)) bad("LabelValue", *value, "an integer");
    int64_t layer = value ? 0 : n;
    if (const std::string* l = get("Layer"))
      if (!parseInt64(*l, layer) || layer < 0 || layer > 1000000) bad("Layer", *l, "a layer number >= 0");
    info.layer = static_cast<int>(layer);
    if (const std::string* c = get("Color")) {
      auto parts = words(*c);
      double rgb[3];
      bool ok = parts.size() == 3;
      for (size_t i = 0; ok && i < 3; ++i) ok = parseNumber(parts[i], rgb[i]) && rgb[i] >= 0 && rgb[i] <= 1;
      if (!ok) bad("Color", *c, "three numbers 0..1 (\"r g b\")");
      info.colour = {rgb[0], rgb[1], rgb[2], 1.0};
      info.hasColour = true;
    }
    if (const LabelInfo* twin = table.byValue(info.value, info.layer))
      badInput(file, prefix + "LabelValue " + std::to_string(info.value) + " in layer " +
                         std::to_string(info.layer) + " is also the value of segment " +
                         quoteText(twin->name, '"'));
    table.labels.push_back(info);
  }
  return table;
}

namespace {

struct TableReader {
  const std::string& path;
  int line = 0;

  [[noreturn]] void fail(const std::string& problem) const {
    badInput(path + ":" + std::to_string(line) + ": " + problem);
  }
  int64_t integer(const std::string& word, const char* what, int64_t lo, int64_t hi) const {
    int64_t v = 0;
    if (!parseInt64(word, v) || v < lo || v > hi)
      fail(std::string(what) + " " + quoteText(word, '"') + " is not an integer " +
           std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }
  double unitNumber(const std::string& word, const char* what) const {
    double v = 0;
    if (!parseNumber(word, v) || v < 0 || v > 1)
      fail(std::string(what) + " " + quoteText(word, '"') + " is not a number 0..1");
    return v;
  }
  Colour rgb(const std::string& r, const std::string& g, const std::string& b) const {
    return {integer(r, "red", 0, 255) / 255.0, integer(g, "green", 0, 255) / 255.0,
            integer(b, "blue", 0, 255) / 255.0, 1.0};
  }

  // 3D Slicer: "value name r g b a" (a optional), names without spaces; a
  // name with spaces is read when the last four words are the colour.
  LabelInfo slicerLine(const std::vector<std::string>& w) const {
    if (w.size() < 5)
      fail("expected \"value name r g b a\" (3D Slicer colour table), got " +
           std::to_string(w.size()) + " words");
    LabelInfo info;
    info.value = integer(w[0], "value", INT64_MIN, INT64_MAX);
    const size_t colour = w.size() == 5 ? 2 : w.size() - 4;
    for (size_t i = 1; i < colour; ++i) info.name += (i > 1 ? " " : "") + w[i];
    info.colour = rgb(w[colour], w[colour + 1], w[colour + 2]);
    if (w.size() > 5) info.colour.a = integer(w[colour + 3], "alpha", 0, 255) / 255.0;
    info.hasColour = true;
    return info;
  }

  // ITK-SNAP: `IDX -R- -G- -B- -A-- VIS MSH "LABEL"`, alpha 0..1.
  LabelInfo itkSnapLine(const std::string& text) const {
    const size_t open = text.find('"'), close = text.rfind('"');
    if (open == std::string::npos || close == open)
      fail("expected IDX R G B A VIS MSH \"LABEL\" (ITK-SNAP label file), the label lacks its quotes");
    if (!trim(std::string_view(text).substr(close + 1)).empty())
      fail("text after the quoted label " + quoteText(text.substr(close + 1), '"'));
    auto w = words(std::string_view(text).substr(0, open));
    if (w.size() != 7)
      fail("expected 7 numbers before the label (IDX R G B A VIS MSH), got " + std::to_string(w.size()));
    LabelInfo info;
    info.value = integer(w[0], "IDX", INT64_MIN, INT64_MAX);
    info.colour = rgb(w[1], w[2], w[3]);
    info.colour.a = unitNumber(w[4], "alpha");
    integer(w[5], "VIS", 0, 1);
    integer(w[6], "MSH", 0, 1);
    info.name = text.substr(open + 1, close - open - 1);
    info.hasColour = true;
    return info;
  }
};

}  // namespace

LabelTable readLabelTableFile(const std::string& path, const ResourceLimits& limits) {
  const std::string text = readFileText(path, limits);
  TableReader reader{path};
  LabelTable table;
  std::unordered_map<int64_t, int> firstLine;
  enum class Format { Unknown, Slicer, ItkSnap } format = Format::Unknown;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = trim(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++reader.line;
    if (line.empty() || line[0] == '#') continue;
    // The first entry decides: ITK-SNAP quotes its labels, Slicer does not.
    if (format == Format::Unknown) format = line.back() == '"' ? Format::ItkSnap : Format::Slicer;
    LabelInfo info = format == Format::ItkSnap ? reader.itkSnapLine(line) : reader.slicerLine(words(line));
    auto [it, inserted] = firstLine.emplace(info.value, reader.line);
    if (!inserted)
      reader.fail("value " + std::to_string(info.value) + " is given twice (first on line " +
                  std::to_string(it->second) + ")");
    if (table.labels.size() >= kMaxLabelValues)
      reader.fail("more than " + std::to_string(kMaxLabelValues) + " labels");
    table.labels.push_back(std::move(info));
  }
  if (table.labels.empty())
    badInput(path, "no labels: expected lines \"value name r g b a\" (3D Slicer) or "
                   "IDX R G B A VIS MSH \"LABEL\" (ITK-SNAP)");
  return table;
}

}  // namespace vf
