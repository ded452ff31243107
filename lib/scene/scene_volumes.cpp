#include "scene/scene_volumes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unordered_set>

#include "core/error.h"
#include "core/parallel.h"
#include "volume/blurred_volume.h"
#include "volume/label_surface.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
#include "volume/resample.h"
#include "volume/scan_smoothing.h"

namespace vf {

namespace {

VoxelData readVolume(const VolumeSpec& spec, const ResourceLimits& limits, const std::string& where) {
  if (spec.provided) {
    limits.checkMemory(spec.location + ": " + where, double(spec.provided->voxelCount()) * 8.0, "");
    return *spec.provided;
  }
  if (!spec.phantom.empty()) {
    try {
      return makePhantom(parsePhantomShape(spec.phantom), spec.phantomSize, 1);
    } catch (const Error& e) {
      badInput(spec.location + ": " + where + ": " + e.what());
    }
  }
  try {
    LoadOptions o = spec.loadOptions(limits);
    o.layer = spec.layer;
    return loadVoxelData(spec.file, o);
  } catch (const Error& e) {
    // Say which scene line asked for the file, then what is wrong with it.
    if (e.kind() != ErrorKind::BadInput) throw;
    badInput(spec.location + ": " + where + ": " + e.what());
  }
}

LabelTable phantomLabels() {
  LabelTable t;
  for (int v = 1; v <= 4; ++v) {
    LabelInfo l;
    l.value = v;
    l.name = kHeadLabelNames[v];
    t.labels.push_back(l);
  }
  return t;
}

std::shared_ptr<LabelMap> makeLabelMap(VoxelData data, const VolumeSpec& spec, const ResourceLimits& limits,
                                       const std::string& where) {
  checkLabelData(data, spec.location + ": " + where + " (kind = \"labels\", " + data.source + ")");
  auto map = std::make_shared<LabelMap>();
  map->name = spec.name;
  if (!spec.labelsFile.empty()) {
    try {
      map->table = readLabelTableFile(spec.labelsFile, limits);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      badInput(spec.location + ": " + where + ": labels_file: " + e.what());
    }
  } else if (spec.phantom == "head-labels") {
    map->table = phantomLabels();
  } else {
    map->table = labelTableFromMetadata(data.metadata, data.source);
  }
  map->data = std::move(data);
  return map;
}

// The indicator of `values` on the label grid, blurred by the spec's σ.
VoxelData indicator(const LabelMap& map, const std::vector<int64_t>& values, const VolumeSpec& spec,
                    const ResourceLimits& limits, int threads, const std::string& where) {
  const VoxelData& d = map.data;
  std::unordered_set<int64_t> want(values.begin(), values.end());
  VoxelData out;
  out.copyGrid(d);
  out.type = ScalarType::Float32;
  out.formatRange = {0.0, 1.0};
  out.source = d.source + " labels " + [&] {
    std::string s;
    for (int64_t v : values) s += (s.empty() ? "" : ",") + std::to_string(v);
    return s;
  }();
  size_t inside = 0;
  for (float v : d.values) inside += want.count(int64_t(std::llround(v))) != 0;
  if (inside == 0) badInput(spec.location + ": " + where + ": its labels select no voxel of \"" + map.name + "\"");
  std::array<double, 3> sigma{};
  for (int a = 0; a < 3; ++a) sigma[size_t(a)] = spec.smoothMm > 0 ? spec.smoothMm / d.spacing[a] : spec.smoothVoxels;
  out.values = labelSurfaceField(d, values, sigma, spec.smoothing, limits, spec.location + ": " + where, threads);
  return out;
}

}  // namespace

std::vector<int64_t> resolveLabels(const LabelMap& map, const std::vector<std::string>& wanted,
                                   const std::string& where) {
  std::vector<int64_t> out;
  for (const auto& w : wanted) {
    char* end = nullptr;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (!w.empty() && *end == '\0') {
      out.push_back(v);
      continue;
    }
    const LabelInfo* l = map.table.byName(w);
    if (!l) {
      const std::string known = map.table.knownNames();
      badInput(where + ": \"" + map.name + "\" has no label named \"" + w + "\" (known: " +
               (known.empty() ? "none: it has no label names; give values" : known) + ")");
    }
    out.push_back(l->value);
  }
  return out;
}

SceneVolumes loadSceneVolumes(Session& session, const Scene& scene, int threads) {
  Progress& progress = session.progress();
  const ResourceLimits limits = session.limits().resolved();
  SceneVolumes out;
  double used = 0.0;
  for (size_t i = 0; i < scene.volumes.size(); ++i) {
    const VolumeSpec& spec = scene.volumes[i];
    const std::string where = scene.volumes.size() == 1 && spec.name == "main" ? "[volume]" : "volume \"" + spec.name + "\"";
    if (i > 0) session.throwIfInterrupted("loading the volumes");
    // What the earlier volumes left: the loaders refuse before allocating.
    ResourceLimits left = limits;
    const double rest = double(limits.maxMemory) - used;
    if (i > 0 && rest < 1.0)
      badInput(spec.location + ": " + where + ": no memory left under --max-memory " + formatBytes(double(limits.maxMemory)) +
               " after the earlier volumes (" + formatBytes(used) + ")");
    left.maxMemory = uint64_t(std::max(rest, 1.0));
    progress.begin("load volume " + spec.name);
    std::shared_ptr<const LabelMap> labels;
    std::vector<int64_t> selected;
    VoxelData data;
    std::string smoothNote;
    if (spec.derived()) {
      const SceneVolume& src = out.entries.at(size_t(spec.fromIndex));
      labels = src.labels;
      selected = resolveLabels(*src.labels, spec.select, spec.location + ": " + where);
      data = indicator(*src.labels, selected, spec, left, threads, where);
    } else {
      data = readVolume(spec, left, where);
      if (spec.labels) labels = makeLabelMap(data, spec, left, where);
      else if (spec.smoothMm > 0) {
        // On the scan's own grid, before it is placed in the scene's frame:
        // σ is in the scan's mm along each of its own axes.
        session.throwIfInterrupted("loading the volumes");
        const ScanSmoothing sm = smoothScan(data, spec.smoothMm, left, spec.location + ": " + where, threads);
        char note[160];
        std::snprintf(note, sizeof note, ", smoothed: sigma %.3g x %.3g x %.3g voxels in %.2f s", sm.sigmaVoxels[0],
                      sm.sigmaVoxels[1], sm.sigmaVoxels[2], sm.seconds);
        smoothNote = note;
      }
    }
    if (i > 0) {
      const Volume& frame = out.frame();
      const PatientBox a = patientBox(data), b = patientBox(frame);
      if (!a.overlaps(b))
        badInput(spec.location + ": " + where + " does not overlap volume \"" + out.entries.front().name + "\": " +
                 a.describe() + " against " + b.describe());
      if (!sameLattice(data, frame)) {
        // Labels keep their values (nearest); intensities interpolate.
        float background = data.values.empty() ? 0.0f : *std::min_element(data.values.begin(), data.values.end());
        if (spec.labels || spec.derived()) background = 0.0f;
        data = resampleOnto(data, frame, spec.labels ? Interpolation::Nearest : Interpolation::Trilinear, background,
                            left, spec.location + ": " + where, threads);
      }
    }
    SceneVolume entry{spec.name, Volume(std::move(data)), std::move(labels), std::move(selected)};
    if (spec.cubic) entry.volume.setSurfaceInterpolation(SurfaceInterpolation::Cubic);
    // The volume, and the upload a device makes of it (4 bytes a voxel).
    used += entry.volume.bytes() + double(entry.volume.dense().size()) * 4.0;
    if (entry.labels) used += double(entry.labels->data.values.size()) * 4.0;
    const auto& dims = entry.volume.dims();
    progress.end(entry.volume.source() + " " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                 std::to_string(dims[2]) + smoothNote +
                 (spec.cubic ? ", cubic interpolation" : ""));
    out.entries.push_back(std::move(entry));
  }
  return out;
}

void applyLabelColours(Scene& scene, const SceneVolumes& volumes) {
  for (auto& spec : scene.swarms) {
    if (!spec.colourFromLabel) continue;
    const LabelMap* map = nullptr;
    int64_t value = 0;
    const SceneVolume& own = volumes.entries.at(size_t(spec.volumeIndex));
    if (!own.selected.empty()) {
      map = own.labels.get();
      value = own.selected.front();
    } else if (spec.region.kind == RegionSpec::Kind::Labels) {
      const SceneVolume& r = volumes.entries.at(size_t(spec.region.volumeIndex));
      map = r.labels.get();
      value = r.selected.empty() ? resolveLabels(*map, spec.region.labels, spec.site).front() : r.selected.front();
    }
    if (!map)
      badInput(spec.site + ": colour = \"label\" needs a label to take it from: a derived volume ('from') or a "
                           "[swarm.region] on a label map");
    const LabelInfo* l = map->table.byValue(value);
    if (!l || !l->hasColour)
      badInput(spec.site + ": colour = \"label\": label " + std::to_string(value) + " of \"" + map->name +
               "\" has no colour (give a labels_file with colours, or a colour of its own)");
    spec.style.colour = l->colour;
  }
}

}  // namespace vf
