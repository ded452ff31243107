// Scene files (TOML): the volume, camera, output, visibility buffer and a list
// of swarms, each with its style, its filter settings, its script (an ordered
// list of behaviours) and its visualiser. Parsing builds every plugin from its
// table, so a misspelt key fails before any volume is loaded; prepareScene
// then checks what depends on the volume (iso-values against its range).
// Every error carries the scene file and line. docs/scene-format.md is the
// reference.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "behaviours/behaviour.h"
#include "core/colour.h"
#include "view/camera.h"
#include "particles/swarm.h"
#include "view/view.h"
#include "view/visibility.h"
#include "styles/visualiser.h"
#include "volume/loaders/loaders.h"

namespace vf {

class Volume;

struct VolumeSpec {
  std::string file;     // resolved against the scene's folder; empty for a phantom
  std::string grid;     // .vdb grid name
  std::string series;   // DICOM series (UID or 1-based index)
  bool allowOutsideData = false;  // header data files outside the header's folder
  std::string phantom;  // head, sphere, cylinder, torus
  int phantomSize = 128;
  std::string location;  // file:line of [volume]
  // What the loaders get; the runner adds the session's limits.
  LoadOptions loadOptions(const ResourceLimits& limits) const { return {grid, series, allowOutsideData, limits}; }
};

struct OutputSpec {
  std::vector<std::string> files;  // as written in the scene
  double widthMm = 150, heightMm = 150, marginMm = 0, dpi = 200;
  Colour background{1, 1, 1, 1};  // alpha 0: transparent
  bool interleave = true;         // output/compose.h
  Page page() const;
};

struct ScriptStep {
  std::string type;
  std::unique_ptr<Behaviour> behaviour;
};

struct SwarmSpec {
  // A duplicate (thesis B.1 "x2") starts from a copy of another swarm's flies
  // as that swarm's script left them; -1 when the swarm makes its own.
  int copyOf = -1;
  SwarmStyle style;
  FilterSettings filter;
  Swarm swarm;  // the flies, made by the script
  std::vector<ScriptStep> script;
  std::string visualiserType;
  std::unique_ptr<Visualiser> visualiser;
  // Stroke segments a visualiser draws per fly (its 'segments' key; 1 for
  // dots), for the memory estimate made before drawing.
  int segmentsPerFly = 1;
  // No flies after the script is an error unless the scene allows it.
  bool allowEmpty = false;
  std::string site;  // "file:line: swarm \"name\"" for messages
};

struct Scene {
  std::string file;  // for messages ("<default scene>" when embedded)
  std::string dir;   // folder relative paths resolve against
  uint64_t seed = 1;
  VolumeSpec volume;
  CameraSettings camera;
  OutputSpec output;
  LightSettings light;
  BufferSettings visibility;
  std::vector<SwarmSpec> swarms;
};

// `overrides` are "KEY.PATH=VALUE" settings applied to the file's tables
// before they are read, e.g. "swarm.1.visualiser.threshold=0.8" (arrays of
// tables are indexed from 1; VALUE is TOML: 0.8, true, "A4", [0, 1, 1]).
// `limits` bound reading the file (the session's).
Scene parseSceneFile(const std::string& path, const ResourceLimits& limits,
                     const std::vector<std::string>& overrides = {});
Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir,
                     const std::vector<std::string>& overrides = {});
// Checks every plugin against the loaded volume (Behaviour::prepare).
void prepareScene(Scene& scene, const Volume& volume, const ResourceLimits& limits);

// The embedded default scene (the phantom head), used by `volumeflies demo`.
const std::string& defaultSceneText();

}  // namespace vf
