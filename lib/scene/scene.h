// Scene files (TOML): the volume, camera, output and a list of swarms, each
// with its script (an ordered list of behaviours) and its visualiser. Parsing
// is two-phase because plugins validate against the volume (iso-values must
// lie in its range): parseScene reads and checks the structure, buildScene
// constructs the plugins once the volume is loaded. Every error carries the
// scene file and line. docs/scene-format.md is the reference.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "drawing/drawing.h"
#include "render/camera.h"
#include "swarm/plugin.h"
#include "swarm/swarm.h"

namespace vf {

class Volume;

struct VolumeSpec {
  std::string file;     // resolved against the scene's folder; empty for a phantom
  std::string grid;     // .vdb grid name
  std::string phantom;  // head, sphere, cylinder, torus
  int phantomSize = 128;
  std::string location;  // file:line of [volume]
};

struct OutputSpec {
  std::vector<std::string> files;  // as written in the scene
  double widthMm = 150, heightMm = 150, dpi = 200;
  Colour background{1, 1, 1, 1};
};

struct ScriptStep {
  std::string type;
  std::unique_ptr<Behaviour> behaviour;
};

struct SwarmSpec {
  Swarm swarm;  // settings (name, colour, order, toggles); flies come from the script
  std::vector<ScriptStep> script;
  std::string visualiserType;
  std::unique_ptr<Visualiser> visualiser;
};

struct Scene {
  std::string file;  // for messages ("<default scene>" when embedded)
  std::string dir;   // folder relative paths resolve against
  uint64_t seed = 1;
  VolumeSpec volume;
  CameraSettings camera;
  OutputSpec output;
  std::vector<SwarmSpec> swarms;
  std::shared_ptr<toml::table> root;  // keeps plugin tables alive until buildScene
};

Scene parseSceneFile(const std::string& path);
Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir);
// Builds every behaviour and visualiser against the loaded volume.
void buildScene(Scene& scene, const Volume& volume);

// The embedded default scene (the phantom head), used by `volumeflies demo`.
const std::string& defaultSceneText();

}  // namespace vf
