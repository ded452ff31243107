// The embedded default scene: the synthetic CT head, its skin located by
// brute force, spread evenly and drawn as the dots the view sees (cone-splat
// hidden-surface removal) in a three-quarter view. It needs no files,
// so `volumeflies demo` works on a fresh machine.
#include "scene/scene.h"

namespace vf {

const std::string& defaultSceneText() {
  static const std::string text = R"TOML(# VolumeFlies default scene: the phantom head's skin as evenly spread dots.
seed = 1

[volume]
phantom = "head"
size = 128

[camera]
projection = "orthographic"
azimuth = 35
elevation = 15
zoom = 1.45

[output]
files = ["head.svg", "head.pdf", "head.png"]
width_mm = 120
height_mm = 120
dpi = 200

[[swarm]]
name = "skin"
colour = "#202020"
filter = true

[[swarm.script]]
type = "InitIsoBruteforce"
iso = 40
step = 0.008

[[swarm.script]]
type = "DistributeFloaters"
steps = 25

[swarm.visualiser]
type = "Dots"
radius = 0.45
)TOML";
  return text;
}

}  // namespace vf
