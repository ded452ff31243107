// volumeflies turntable SCENE.toml: the scripts once, then a sweep of views
// as numbered PNG (and SVG) frames, an MP4 and turntable.json with the
// frames' coherence (lib/animation/turntable.h).
#include <cmath>
#include <cstdio>
#include <memory>

#include "animation/turntable.h"
#include "commands.h"
#include "core/file_io.h"
#include "core/text.h"

namespace vf::cli {

namespace {

struct TurntableArgs : RenderArgs {
  int frames = 0;
  double degrees = std::nan(""), elevation = std::nan(""), fps = 0;
  bool svg = false, noVideo = false, noPng = false;
  int parallel = 0;
  bool json = false;
};

void runTurntable(const TurntableArgs& a, const Common& common) {
  Session& session = common.session;
  session.progress().setQuiet(common.quiet);
  Scene scene = parseSceneFile(a.scene, session.limits(), a.set);
  TurntableSettings t;
  static_cast<AnimationSpec&>(t) = scene.animation;
  if (a.frames > 0) t.frames = a.frames;
  if (!std::isnan(a.degrees)) t.degrees = a.degrees;
  if (!std::isnan(a.elevation)) t.elevation = a.elevation;
  if (a.fps > 0) t.fps = a.fps;
  if (a.svg) t.svg = true;
  if (a.noPng) t.png = false;
  if (a.noVideo) t.video = false;
  t.parallelFrames = a.parallel;
  checkTurntable(t);
  const RunOptions opt = toRunOptions(a);
  // Beside the scene by default, as its other outputs go.
  const std::string dir = !a.out.empty() ? a.out : resolveRelative(scene.dir, "turntable");
  const SceneVolumes volumes = loadSceneVolumes(session, scene, opt.threads);
  runScripts(session, scene, volumes, opt);
  const TurntableResult r = renderTurntable(session, scene, volumes, t, dir, opt.threads);
  for (size_t i = 0; i < r.swarms.size(); ++i) {
    double lo = 2.0, sum = 0.0;
    int n = 0;
    for (double c : r.coherence[i])
      if (c >= 0) {
        lo = std::min(lo, c);
        sum += c;
        ++n;
      }
    if (!common.quiet && n > 0)
      std::fprintf(stderr, "turntable: %s: marks kept frame to frame: min %.3f, mean %.3f\n", r.swarms[i].c_str(), lo,
                   sum / n);
  }
  if (!r.note.empty()) std::fprintf(stderr, "turntable: %s\n", r.note.c_str());
  if (!common.quiet)
    std::fprintf(stderr, "turntable: %d frames, %.3f s per frame, %.1f s in all\n", r.frames, r.secondsPerFrame,
                 r.seconds);
  std::printf("%s/turntable.json\n", dir.c_str());
}

}  // namespace

void addTurntable(CLI::App& app, Common& common) {
  auto a = std::make_shared<TurntableArgs>();
  auto* c = app.add_subcommand("turntable",
                               "run a scene's scripts once, then render a sweep of views: numbered PNG frames, an MP4 "
                               "and turntable.json (frame coherence)");
  c->add_option("SCENE", a->scene, "scene file (.toml); its [animation] table gives the defaults")->required();
  c->add_option("--out", a->out, "frames folder (default: turntable/ beside the scene)");
  c->add_option("--frames", a->frames, "frames in the sweep (default 72)")->check(CLI::Range(1, 100000));
  c->add_option("--degrees", a->degrees, "azimuth sweep in degrees (default 360)")->check(CLI::Range(-3600.0, 3600.0));
  c->add_option("--elevation", a->elevation, "camera elevation for every frame (default: the scene's)")
      ->check(CLI::Range(-90.0, 90.0));
  c->add_option("--fps", a->fps, "video frames per second (default 24)")->check(CLI::Range(0.1, 240.0));
  c->add_flag("--svg", a->svg, "write frame_NNNN.svg as well");
  c->add_flag("--no-png", a->noPng, "no PNG frames (and so no video)");
  c->add_flag("--no-video", a->noVideo, "no turntable.mp4");
  c->add_option("--parallel-frames", a->parallel, "frames drawn at once (0 = as cores and memory allow)")
      ->check(CLI::Range(0, 64));
  c->add_option("--set", a->set, "override a scene key, KEY.PATH=VALUE (TOML value); repeatable");
  addComputeOptions(c, *a, common.session);
  c->callback([a, &common] { runTurntable(*a, common); });
}

}  // namespace vf::cli
