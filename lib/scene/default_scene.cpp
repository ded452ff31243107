// The embedded default scene: the synthetic CT head drawn as a pen-and-ink
// figure — the skull in scale-based stipples (thesis 5.2.1) seen through the
// skin, which is density-stippled context without hidden-surface removal
// (5.2.2, figure 5.10b). It needs no files, so `volumeflies demo` works on a
// fresh machine.
#include <string>

#include "core/error.h"
#include "scene/scene.h"

namespace vf {

namespace {

// Both swarms are located on the same lattice and evened out alike; only
// their iso-values differ.
std::string locateAndSpread(const std::string& iso) {
  return "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + iso +
         "\nstep = 0.005\n\n[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 25\n";
}

}  // namespace

const std::string& defaultSceneText() {
  static const std::string text = R"TOML(# VolumeFlies default scene: the phantom head, skull stippled under its skin.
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

# The light is at the eye (the default): surfaces facing the viewer are
# brightest, so contours come out dark by themselves.

[[swarm]]
name = "skull"
colour = "#1a1a1a"
filter = true                 # only the skull surface the eye sees

)TOML" + locateAndSpread("200") + R"TOML(
# Even spacing: no rings left from the locating lattice in the mid-tones
# (docs/redistribution.md). Fewer rounds than the defaults: the phantom's
# smooth skull settles in three, and the demo stays quick.
[[swarm.script]]
type = "ControlPopulation"
rounds = 3
final_steps = 10
finish = 2

[swarm.visualiser]
type = "StippleScaled"        # dot size by tone, S = S_max f(L)
max_size = "1 spacing"
power = 0.5
threshold = 0.9               # the brightest parts stay paper-white

[[swarm]]
name = "skin"
colour = "#8a5a44"
filter = false                # transparent: neither hides nor is hidden

)TOML" + locateAndSpread("40") + R"TOML(
[swarm.visualiser]
type = "StippleDensity"       # dots only where the skin turns away: its outline
size = "0.12 mm"
power = 1.0
threshold = 0.5
)TOML";
  return text;
}

std::string isoSceneText(const std::string& iso, const std::string& style) {
  std::string visualiser;
  if (style == "stipple")
    visualiser = "type = \"StippleScaled\"        # dot size by tone\nmax_size = \"1 spacing\"\npower = 0.5\n"
                 "threshold = 0.9\n";
  else if (style == "contours")
    visualiser = "type = \"SilhouetteFollow\"     # strokes along the outline\nthreshold = 0.4\nsegments = 10\n"
                 "length = 0.005\nwidth = \"0.5 pt\"\nscale = 1.5\nspacing = 0.004\n";
  else
    badInput("style \"" + style + "\": expected \"stipple\" or \"contours\"");
  return "# One iso-surface of the volume named main, drawn in " + style +
         " with hidden-surface removal: a starting point to edit.\nseed = 1\n\n[volume]\n"
         "# file = \"scan.nii.gz\"       # or give the volume in memory (Python: volumes={\"main\": vol})\n\n"
         "[camera]\nazimuth = 30\nelevation = 15\nzoom = 1.1\n\n"
         "[output]\nfiles = [\"figure.svg\", \"figure.pdf\", \"figure.png\"]\nwidth_mm = 120\nheight_mm = 120\n\n"
         "[[swarm]]\nname = \"surface\"\ncolour = \"#1a1a1a\"\nfilter = true\n\n" +
         locateAndSpread(iso) +
         (style == "contours" ? "\n[[swarm.script]]\ntype = \"Curvature\"\nscale = 1.5\n" : "") +
         "\n[swarm.visualiser]\n" + visualiser;
}

}  // namespace vf
