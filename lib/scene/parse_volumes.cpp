// [volume] and [[volume]]: the scene's volumes, read, made or derived.
#include <cmath>

#include "core/error.h"
#include "core/file_io.h"
#include "scene/scene_parse.h"

namespace vf::scene_parse {

namespace {

void parseOne(Scene& s, const toml::table& t, const std::string& where, bool named) {
  VolumeSpec v;
  Params p(&t, s.file, where);
  if (named) {
    v.name = p.getString("name", "", "the name swarms, regions and derived volumes use");
    if (v.name.empty()) p.fail("name", "every [[volume]] needs a name (e.g. name = \"ct\")");
  }
  const std::string kind = p.getString("kind", "scan", "scan (intensities) or labels (an integer label map)");
  std::string file = p.getString("file", "", "volume file (.vdb .nrrd .nhdr .seg.nrrd .mha .mhd .vti .nii .nii.gz .desc, a DICOM folder)");
  v.grid = p.getString("grid", "", "grid name inside a .vdb file");
  v.series = p.getString("series", "", "DICOM series: SeriesInstanceUID or 1-based index");
  v.allowOutsideData = p.getBool("allow_outside_data", false, "let a header name a data file outside its own folder");
  v.phantom = p.getString("phantom", "", "synthetic volume: head, head-labels, sphere, cylinder, torus, box");
  v.phantomSize = int(p.getInt("size", 128, 16, 1024, "phantom resolution (voxels per side)"));
  const std::string labelsFile = p.getString("labels_file", "", "colour table naming the labels: 3D Slicer (value name r g b a) or ITK-SNAP");
  v.layer = int(p.getInt("layer", -1, -1, 255, "layer of a layered .seg.nrrd (0-based); -1 = its only layer"));
  v.from = p.getString("from", "", "derive from this label map: the indicator of `labels`, blurred by `smooth`");
  v.smoothVoxels = p.getDouble("smooth", 1.0, "derived: Gaussian sigma in voxels of the label grid (0 = the raw, terraced indicator)");
  v.smoothMm = p.getDouble("smooth_mm", 0.0, "scan: Gaussian sigma in mm smoothing the scan for everything that samples it (0 = off); derived: the same sigma as smooth, in mm (wins over smooth)");
  const std::string interpolation = p.getString("interpolation", "linear", "scans and derived volumes: the field location and reprojection place flies on and take their normals from: linear (trilinear, central-difference gradients) or cubic (the Catmull-Rom tricubic through the voxels, analytic gradient)");
  const std::string method = p.getString("smoothing", "constrained", "derived: constrained (signed distance smoothed, kept to the labels) or blur (the indicator blurred)");
  p.declare("labels", "array", "derived: label values or names to select, e.g. [6] or [\"liver\", \"spleen\"]");
  v.location = p.location(t.contains("file") ? "file" : t.contains("phantom") ? "phantom" : t.contains("from") ? "from" : "name");
  p.checkAllUsed();
  if (kind != "scan" && kind != "labels") p.fail("kind", "'kind' must be \"scan\" or \"labels\", got \"" + kind + "\"");
  v.labels = kind == "labels";
  if (method != "constrained" && method != "blur") p.fail("smoothing", "'smoothing' must be \"constrained\" or \"blur\", got \"" + method + "\"");
  v.smoothing = method == "blur" ? LabelSmoothing::Blur : LabelSmoothing::Constrained;
  if (interpolation != "linear" && interpolation != "cubic")
    p.fail("interpolation", "'interpolation' must be \"linear\" or \"cubic\", got \"" + interpolation + "\"");
  v.cubic = interpolation == "cubic";
  if (v.labels && v.cubic)
    p.fail("interpolation", "'interpolation' shapes the surface of a scan or derived volume; a label map's values "
                            "are labels, not intensities: give it to a derived volume (from = \"" +
                            (v.name.empty() ? std::string("main") : v.name) + "\", labels = [...]) instead");
  if (!std::isfinite(v.smoothVoxels) || v.smoothVoxels < 0) p.fail("smooth", "'smooth' must be a finite sigma >= 0 voxels");
  if (!std::isfinite(v.smoothMm) || v.smoothMm < 0) p.fail("smooth_mm", "'smooth_mm' must be a finite Gaussian sigma >= 0 mm (0 = off)");
  if (!v.from.empty()) {
    if (!file.empty() || !v.phantom.empty())
      p.fail("from", "a derived volume ('from') reads no 'file' or 'phantom' of its own");
    if (v.labels) p.fail("kind", "a derived volume is a smooth indicator, not a label map: drop kind = \"labels\"");
    for (const char* k : {"grid", "series", "labels_file", "layer"})
      if (t.contains(k)) p.fail(k, std::string("'") + k + "' belongs to the label map a derived volume comes from");
    v.fromIndex = s.volumeIndex(v.from);
    if (v.fromIndex < 0) {
      std::string known;
      for (const auto& o : s.volumes) known += (known.empty() ? "" : ", ") + o.name;
      p.fail("from", "'from' names no earlier volume: \"" + v.from + "\" (known: " + (known.empty() ? "none" : known) + ")");
    }
    if (!s.volumes[size_t(v.fromIndex)].labels)
      p.fail("from", "'from' must name a label map (kind = \"labels\"); \"" + v.from + "\" is a scan");
    const toml::node* sel = t.get("labels");
    if (!sel || !sel->is_array() || sel->as_array()->empty())
      p.fail(sel ? "labels" : "from", "a derived volume needs 'labels': the values or names to select, e.g. labels = [6]");
    for (const auto& e : *sel->as_array()) {
      if (e.is_integer()) v.select.push_back(std::to_string(*e.value<int64_t>()));
      else if (e.is_string()) v.select.push_back(*e.value<std::string>());
      else p.fail("labels", "'labels' entries must be integers (label values) or strings (label names)");
    }
  } else {
    if (t.contains("labels")) p.fail("labels", "'labels' selects from a label map: give 'from' too (or use [swarm.region])");
    if (t.contains("smooth"))
      p.fail("smooth", "'smooth' applies to derived volumes ('from'); a scan is smoothed by smooth_mm (a Gaussian sigma in mm)");
    if (v.labels && v.smoothMm > 0)
      p.fail("smooth_mm", "'smooth_mm' would blur a label map's values into each other: smooth a derived volume "
                          "(from = \"" + (v.name.empty() ? std::string("main") : v.name) + "\", labels = [...]) instead");
    if (file.empty() == v.phantom.empty())
      p.fail(file.empty() ? "" : "phantom", "give exactly one of 'file', 'phantom' or 'from'");
    if (!labelsFile.empty() && !v.labels) p.fail("labels_file", "'labels_file' names the labels of a label map: add kind = \"labels\"");
  }
  if (!file.empty()) v.file = resolveRelative(s.dir, file);
  if (!labelsFile.empty()) v.labelsFile = resolveRelative(s.dir, labelsFile);
  if (s.volumeIndex(v.name) >= 0) p.fail("name", "two volumes are named \"" + v.name + "\": names must be unique");
  s.volumes.push_back(std::move(v));
}

}  // namespace

void parseVolumes(Scene& s, const toml::node* node) {
  if (!node) badInput(s.file + ": missing [volume] table (give file = \"...\" or phantom = \"head\")");
  if (node->is_table()) {
    parseOne(s, *node->as_table(), "[volume]", node->as_table()->contains("name"));
    return;
  }
  if (!node->is_array_of_tables() || node->as_array()->empty())
    badInput(lineOf(s.file, *node) + ": 'volume' must be a [volume] table or [[volume]] tables");
  size_t n = 0;
  for (const auto& t : *node->as_array()) parseOne(s, *t.as_table(), "volume " + std::to_string(++n), true);
  if (s.volumes.size() > 64) badInput(lineOf(s.file, *node) + ": at most 64 volumes in a scene");
}

}  // namespace vf::scene_parse
