// The state behind `volumeflies preview` (issue 23 §2): one scene being
// tuned. It keeps the scene file's text and the settings changed so far
// (as --set overrides, so every value is checked, and every refusal worded,
// exactly as the CLI does), the loaded volumes, each swarm's flies after
// every script step, and the current picture. A change to a per-view key
// (camera, light, visualiser, page) redraws the view only; a change to a
// script step re-runs that swarm's script from the step; anything else
// re-runs the scripts (and reloads the volumes when a volume key changed).
// Not thread-safe: the HTTP layer (preview_http.h) serialises calls.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/runner.h"
#include "scene/scene.h"
#include "scene/scene_volumes.h"
#include "preview/step_snapshots.h"

namespace vf {

class Session;

struct PreviewOptions {
  RunOptions run;
  // ID-buffer side for the preview's pictures (0: the scene's own, so the
  // preview shows exactly what export writes); export always uses the scene's.
  int resolution = 0;
  // Bytes the kept flies of every script step may take (0: a quarter of the
  // session's --max-memory); preview/step_snapshots.h says what goes first.
  uint64_t keepBytes = 0;
};

class PreviewState {
 public:
  // Parses, loads, runs the scripts and draws the first picture; BadInput
  // as `render` would throw it.
  PreviewState(Session& session, const std::string& scenePath, const PreviewOptions& opt);
  ~PreviewState();

  // What the page shows and edits (the shape is in docs/preview.md).
  nlohmann::json state() const;
  const std::string& svg() const { return svg_; }
  // The same picture split by place for painting (preview/tiled_svg.h).
  const std::string& tiledSvg() const;
  // The same picture's marks for the page's canvas (preview/marks_binary.h).
  const std::string& marksBin() const { return marksBin_; }

  // Applies {"KEY.PATH": value, ...} (values JSON numbers, bools, strings or
  // arrays of numbers) and redraws. On BadInput nothing changes.
  void set(const nlohmann::json& changes);
  // Writes NAME.tuned.toml beside the scene (refused when it exists unless
  // overwrite); returns its path.
  std::string save(bool overwrite);
  // Writes the scene's outputs as `render` would; returns their paths.
  std::vector<std::string> exportOutputs();

  // The tuned scene as TOML text (what save writes).
  std::string tunedText() const;
  std::string tunedPath() const;
  const std::vector<std::string>& overrides() const { return overrideList_; }
  uint64_t keptBytes() const { return snapshots_.bytes(); }

 private:
  std::vector<std::string> overridesWith(const std::map<std::string, std::string>& changes) const;
  void run(Scene next, const std::map<std::string, std::string>& changed);
  void draw();
  // Each volume's histogram and suggested iso-values, as `info` finds them.
  static nlohmann::json volumesState(const Scene& scene, const SceneVolumes& volumes);

  Session& session_;
  std::string path_, dir_, text_;
  PreviewOptions opt_;
  std::map<std::string, std::string> overrides_;  // key -> TOML value text
  std::vector<std::string> overrideList_;          // as KEY=VALUE, in key order
  Scene scene_;
  std::unique_ptr<SceneVolumes> volumes_;
  // Per swarm, its flies after each script step (index k: after step k).
  StepSnapshots snapshots_;
  nlohmann::json volumesJson_;
  std::string svg_, marksBin_;
  mutable std::string tiled_;  // made on the first request after each draw
  double width_ = 0, height_ = 0;
  double seconds_ = 0.0;
  size_t dots_ = 0, marks_ = 0;
  std::vector<size_t> marksPerSwarm_;
  std::vector<std::string> rerun_;
};

// A JSON value as the TOML text of a --set override; BadInput naming `key`
// for what TOML cannot hold (null, objects, nested arrays of strings...).
std::string tomlValueText(const std::string& key, const nlohmann::json& v);

}  // namespace vf
