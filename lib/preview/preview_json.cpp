// PreviewState::state(): what the page shows and edits, built from the
// plugin registry (the same source as `volumeflies list`) and the scene's
// current table.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "behaviours/behaviour.h"
#include "preview/preview.h"
#include "scene/scene_table.h"
#include "styles/visualiser.h"
#include "volume/histogram.h"
#include "volume/volume.h"

namespace vf {

namespace {

nlohmann::json toJson(const toml::node& n) {
  if (auto v = n.as_boolean()) return v->get();
  if (auto v = n.as_integer()) return v->get();
  if (auto v = n.as_floating_point()) return v->get();
  if (auto v = n.as_string()) return v->get();
  if (auto a = n.as_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : *a) out.push_back(toJson(e));
    return out;
  }
  if (auto t = n.as_table()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : *t) out[std::string(k.str())] = toJson(v);
    return out;
  }
  return nullptr;  // dates and times: no scene key takes one
}

// What the page's control for a parameter is: the registry's type names
// (`volumeflies list`) mapped to the few kinds of control there are.
std::string controlType(const std::string& type) {
  if (type == "number") return "float";
  if (type == "integer") return "int";
  if (type == "boolean") return "bool";
  if (type == "iso-value") return "iso";
  if (type == "string") return "string";
  return "number or text";
}

// The default as a value: a number or boolean when it reads as one.
nlohmann::json defaultValue(const ParamInfo& q) {
  const std::string& d = q.defaultValue;
  if (d == "true" || d == "false") return d == "true";
  char* end = nullptr;
  const double v = std::strtod(d.c_str(), &end);
  if (!d.empty() && end && *end == 0) return v;
  if (d == "-") return nullptr;
  return d;
}

nlohmann::json params(const std::vector<ParamInfo>& infos, const toml::table* current, const std::string& prefix) {
  nlohmann::json out = nlohmann::json::array();
  for (const ParamInfo& q : infos) {
    if (q.key == "type") continue;
    nlohmann::json p;
    p["key"] = prefix + q.key;
    p["name"] = q.key;
    p["type"] = controlType(q.type);
    const toml::node* n = current ? current->get(q.key) : nullptr;
    p["value"] = n ? toJson(*n) : defaultValue(q);
    p["default"] = q.defaultValue;
    p["help"] = q.help;
    p["min"] = nullptr;
    p["max"] = nullptr;
    const size_t dots = q.range.find("..");
    if (dots != std::string::npos) {
      p["min"] = std::strtod(q.range.substr(0, dots).c_str(), nullptr);
      p["max"] = std::strtod(q.range.substr(dots + 2).c_str(), nullptr);
    }
    out.push_back(p);
  }
  return out;
}

const toml::table* tableAt(const toml::table* t, const std::string& key) {
  return t ? (*t)[key].as_table() : nullptr;
}

const toml::table* entryAt(const toml::table* t, const std::string& key, size_t i) {
  const toml::array* a = t ? (*t)[key].as_array() : nullptr;
  return a && i < a->size() ? (*a)[i].as_table() : nullptr;
}

nlohmann::json volumeJson(const std::string& name, const Volume& v) {
  const auto& values = v.dense();
  float lo = values.empty() ? 0.f : values[0], hi = lo;
  for (float x : values) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  nlohmann::json j;
  j["name"] = name;
  j["lo"] = v.toRaw(lo);
  j["hi"] = v.toRaw(hi);
  j["histogram"] = nlohmann::json::array();
  j["suggestions"] = nlohmann::json::array();
  if (!(hi > lo)) return j;
  // As `info` finds them: 256 bins over the data's range; the page gets 64.
  const Histogram fine = makeHistogram(values, lo, hi, 256);
  for (size_t b = 0; b < 64; ++b) {
    uint64_t c = 0;
    for (size_t k = 0; k < 4; ++k) c += fine.counts[4 * b + k];
    j["histogram"].push_back(c);
  }
  // The values `info` suggests and a scene names "suggested:N" (found on
  // the raw values, as `info` bins them), so the page's N-th is the scene's.
  const auto& named = v.namedIsoValues().suggested;
  for (size_t k = 0; k < named.size(); ++k)
    j["suggestions"].push_back({{"value", named[k].value}, {"label", named[k].separates},
                                {"name", "suggested:" + std::to_string(k + 1)}});
  if (const auto& outer = v.namedIsoValues().outer) j["otsu_outer"] = {{"value", outer->value}, {"label", outer->separates}};
  j["otsu"] = nlohmann::json::array();
  for (const auto& o : v.namedIsoValues().otsu) j["otsu"].push_back({{"value", o.value}, {"label", o.separates}});
  return j;
}

}  // namespace

nlohmann::json PreviewState::volumesState(const Scene& scene, const SceneVolumes& volumes) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t v = 0; v < scene.volumes.size() && v < volumes.entries.size(); ++v)
    out.push_back(volumeJson(scene.volumes[v].name, volumes.entries[v].volume));
  return out;
}

nlohmann::json PreviewState::state() const {
  const toml::table root = sceneTable(text_, path_, overrideList_);
  nlohmann::json j;
  j["scene"] = std::filesystem::path(path_).filename().string();
  j["tuned"] = std::filesystem::path(tunedPath()).filename().string();
  j["camera"] = {{"azimuth", scene_.camera.azimuthDeg}, {"elevation", scene_.camera.elevationDeg},
                 {"zoom", scene_.camera.zoom}, {"roll", scene_.camera.rollDeg}};
  nlohmann::json light;
  light["space"] = scene_.light.inCamera ? "camera" : "world";
  light["in_camera"] = scene_.light.inCamera;
  if (scene_.light.directions.empty()) {
    light["direction"] = nullptr;
  } else {
    const Vec3d& d = scene_.light.directions.front();
    light["direction"] = {d[0], d[1], d[2]};
  }
  j["light"] = light;
  j["swarms"] = nlohmann::json::array();
  for (size_t i = 0; i < scene_.swarms.size(); ++i) {
    const SwarmSpec& spec = scene_.swarms[i];
    const toml::table* table = entryAt(&root, "swarm", i);
    const std::string prefix = "swarm." + std::to_string(i + 1) + ".";
    nlohmann::json s;
    s["name"] = spec.style.name;
    s["index"] = i + 1;
    s["flies"] = spec.swarm.size();
    s["marks"] = i < marksPerSwarm_.size() ? marksPerSwarm_[i] : 0;
    s["volume"] = scene_.volumes.at(size_t(spec.volumeIndex)).name;
    s["visualiser"] = {{"type", spec.visualiserType},
                       {"params", params(visualiserRegistry().parameters(spec.visualiserType),
                                         tableAt(table, "visualiser"), prefix + "visualiser.")}};
    s["script"] = nlohmann::json::array();
    for (size_t k = 0; k < spec.script.size(); ++k) {
      const std::string stepPrefix = prefix + "script." + std::to_string(k + 1) + ".";
      s["script"].push_back({{"step", k + 1}, {"type", spec.script[k].type},
                             {"params", params(behaviourRegistry().parameters(spec.script[k].type),
                                               entryAt(table, "script", k), stepPrefix)}});
    }
    j["swarms"].push_back(s);
  }
  j["volumes"] = volumesJson_;
  j["render"] = {{"seconds", seconds_}, {"marks", marks_}, {"dots", dots_}, {"rerun", rerun_}, {"kept_bytes", snapshots_.bytes()}};
  j["overrides"] = overrideList_;
  return j;
}

}  // namespace vf
