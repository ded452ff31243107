// Runs a parsed scene: loads its volume, builds its plugins, runs each
// swarm's script, visualises the swarms in draw order and writes the outputs.
// The stages are separate functions so `stats` and the tests can stop early.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "compute/opencl.h"
#include "core/progress.h"
#include "drawing/drawing.h"
#include "scene/scene.h"
#include "volume/volume.h"

namespace vf {

struct RunOptions {
  std::string outDir;              // redirects the scene's outputs when set
  int threads = 0;                 // 0: all cores
  std::optional<uint64_t> seed;    // overrides the scene's seed
  Backend backend = Backend::Auto;  // where per-particle kernels run
  std::string device;               // OpenCL device spec (docs/opencl.md)
  // Called after each script step of each swarm (stats --each-step).
  std::function<void(const SwarmSpec&, size_t step)> afterStep;
};

Volume loadSceneVolume(const Scene& scene, Progress& progress);
void runScripts(Scene& scene, const Volume& volume, const RunOptions& opt, Progress& progress);
Drawing visualise(const Scene& scene, const Volume& volume);
// Returns the paths written.
std::vector<std::string> writeOutputs(const Scene& scene, const Drawing& d, const RunOptions& opt);
// Where an output named `file` in the scene goes.
std::string outputPath(const Scene& scene, const std::string& file, const RunOptions& opt);

}  // namespace vf
