// Runs a parsed scene along the one-way flow: load the volumes, prepare the
// plugins against them, run each swarm's script, then per view compute the
// visibility, visualise the swarms in draw order and write the outputs. The
// stages are separate functions so `stats`, `check-visibility` and the tests
// can stop early or look in between. Every stage runs in the caller's
// Session (core/session.h): its limits, progress, interruption and caches.
#pragma once
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "compute/opencl.h"
#include "core/session.h"
#include "styles/drawing.h"
#include "scene/scene.h"
#include "scene/scene_volumes.h"
#include "view/view.h"
#include "view/visibility.h"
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
  // Called before each swarm's script (the preview, which keeps the flies
  // after every step): may put back the flies of an earlier run into
  // spec.swarm and return the step to go on from (0 = run it all; the
  // script's length = nothing left to run). Absent: every script runs whole.
  std::function<size_t(size_t swarm, SwarmSpec& spec)> resume;
};

// loadSceneVolumes (scene/scene_volumes.h) loads every [[volume]] first.
// Prepares the plugins against their volumes, builds each swarm's domain
// (region and clips), then runs every script, keeping the flies inside.
void runScripts(Session& session, Scene& scene, const SceneVolumes& volumes, const RunOptions& opt);
// The scene's views (one, from [camera], for now). With frame = "drawing"
// the camera fits the flies the scripts made, so call it after runScripts.
std::vector<View> sceneViews(const Scene& scene, const SceneVolumes& volumes);
// Page millimetres per window unit in the view framed on the first volume:
// what behaviours measure page lengths (step_mm, spacing_mm) by.
double pageMmPerUnit(const Scene& scene, const SceneVolumes& volumes);
// The scene's view with `camera` for [camera] (a turntable's frame), fitted
// to the drawing as the scene asks with its scale factor at most maxFit.
View sceneViewFrom(const Scene& scene, const SceneVolumes& volumes, const CameraSettings& camera,
                   double maxFit = std::numeric_limits<double>::infinity());
// Which flies of the filtering swarms this view sees, in scene swarm order.
ViewVisibility sceneVisibility(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view,
                               int threads);
// The scene's swarms as this view shows them.
Drawing visualise(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view,
                  const ViewVisibility& seen);
// Visibility then visualisation of one view: what `render` draws.
Drawing renderView(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view, int threads);
// What particle outputs (.ply, output/ply_writer.h) are written from: the
// volume, the first view and what it sees.
struct ParticleSource {
  const Volume& volume;
  const View& view;
  const ViewVisibility& seen;
};
// Writes the drawing to the .svg/.pdf/.png outputs and the swarms' flies to
// the .ply ones (which need `particles`). Returns the paths written.
std::vector<std::string> writeOutputs(Session& session, const Scene& scene, const Drawing& d, const RunOptions& opt,
                                      const ParticleSource* particles = nullptr,
                                      std::vector<std::string>* notes = nullptr);
// The scene's flies as one PLY point cloud (every swarm, `visible` from
// `seen`); opt.seed, when set, is the seed its header names.
void writeSceneParticles(const Scene& scene, const ParticleSource& particles, const std::string& path,
                         const RunOptions& opt = {});
// Resolves every output path before any work and refuses one that names an
// input (the scene file or the volume).
void checkOutputPaths(const Scene& scene, const RunOptions& opt);
// Where an output named `file` in the scene goes.
std::string outputPath(const Scene& scene, const std::string& file, const RunOptions& opt);

}  // namespace vf
