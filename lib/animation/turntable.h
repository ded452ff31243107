// Turntables (issue 23 §3): the scripts run once, then each frame is a view
// of the same flies from a camera swept round the superior axis, written as
// a numbered PNG (and SVG on request), then encoded to an MP4. Because the
// flies stay on the surface and every mark is attached to a fly (a stipple's
// fly, a hatch's seed), marks persist from frame to frame; `coherence`
// measures it.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "scene/runner.h"
#include "scene/scene.h"
#include "scene/scene_volumes.h"

namespace vf {

class Session;

struct TurntableSettings : AnimationSpec {
  // Frames drawn side by side; 0 = as many as the cores and the memory
  // limit allow (each holds its own ID buffer and PNG raster).
  int parallelFrames = 0;
};

struct TurntableResult {
  int frames = 0;
  double secondsPerFrame = 0.0;   // wall time of the frames / frames
  double seconds = 0.0;           // all of it, the video included
  std::vector<std::string> swarms;
  // Per swarm, per consecutive pair (k, k+1): the share of frame k's marked
  // flies still marked in frame k+1; -1 when frame k marks none.
  std::vector<std::vector<double>> coherence;
  // The same for the flies the visibility stage sees (filtering swarms;
  // empty for the others): how much of the marks' turnover is the view's.
  std::vector<std::vector<double>> visibleCoherence;
  std::vector<std::string> files;  // every file written, frames first
  std::string note;                // e.g. why no video was made
};

// The azimuth and elevation of frame k.
std::array<double, 2> turntableAngles(const Scene& scene, const TurntableSettings& t, int k);

// BadInput for settings no turntable can have (checked before any work).
void checkTurntable(const TurntableSettings& t);

// Runs the frames of an already scripted scene into `dir` (made when
// missing): frame_0001.png …, turntable.mp4, turntable.json. An interrupt
// stops it between frames; the frames written so far stay, and no file is
// ever half-written.
TurntableResult renderTurntable(Session& session, const Scene& scene, const SceneVolumes& volumes,
                                const TurntableSettings& t, const std::string& dir, int threads);

// share of `from`'s flies (sorted, unique) that are also in `to`; -1 when
// `from` is empty.
double persistence(const std::vector<uint32_t>& from, const std::vector<uint32_t>& to);

}  // namespace vf
