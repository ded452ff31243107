#include "animation/turntable.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "animation/video.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/parallel.h"
#include "core/session.h"
#include "output/writer.h"
#include "view/visibility.h"

namespace vf {

namespace {

std::string frameName(int k, const char* ext) {
  char b[32];
  std::snprintf(b, sizeof b, "frame_%04d.%s", k + 1, ext);
  return b;
}

View frameView(const Scene& scene, const SceneVolumes& volumes, double azimuth, double elevation, double maxFactor) {
  CameraSettings cs = scene.camera;
  cs.azimuthDeg = azimuth;
  cs.elevationDeg = elevation;
  return sceneViewFrom(scene, volumes, cs, maxFactor);
}

// Per swarm, the flies the drawing marks (sorted, unique).
std::vector<std::vector<uint32_t>> markedFlies(const Scene& scene, const Drawing& d) {
  std::vector<std::vector<uint32_t>> out(scene.swarms.size());
  std::vector<int> swarmOfLayer(d.layers.size(), -1);
  for (size_t l = 0; l < d.layers.size(); ++l)
    for (size_t i = 0; i < scene.swarms.size(); ++i)
      if (scene.swarms[i].style.name == d.layers[l].name) swarmOfLayer[l] = int(i);
  for (const Mark& m : d.marks.marks) {
    if (m.fly == kNoFly || m.layer >= swarmOfLayer.size() || swarmOfLayer[m.layer] < 0) continue;
    out[size_t(swarmOfLayer[m.layer])].push_back(m.fly);
  }
  for (auto& v : out) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return out;
}

// Bytes one frame in flight holds: its ID buffer (8 per pixel, read back as
// 8 more) at the largest automatic size, and the PNG's raster.
double frameBytes(const Scene& scene, const View& view) {
  std::array<int, 2> px = bufferSize(scene.visibility, view, 0.0);
  double across = std::max(px[0], px[1]);
  if (scene.visibility.resolution == 0) across = std::max(across, double(kMaxAutoBuffer));
  const double png = view.page.pixelsAcross() * view.page.pixelsAcross() * 4.0;
  return across * across * 16.0 + png;
}

}  // namespace

std::array<double, 2> turntableAngles(const Scene& scene, const TurntableSettings& t, int k) {
  double az = scene.camera.azimuthDeg + t.degrees * double(k) / double(t.frames);
  az = std::fmod(az, 360.0);
  if (az < 0) az += 360.0;
  return {az, std::isnan(t.elevation) ? scene.camera.elevationDeg : t.elevation};
}

double persistence(const std::vector<uint32_t>& from, const std::vector<uint32_t>& to) {
  if (from.empty()) return -1.0;
  size_t kept = 0;
  auto j = to.begin();
  for (uint32_t f : from) {
    j = std::lower_bound(j, to.end(), f);
    if (j != to.end() && *j == f) ++kept;
  }
  return double(kept) / double(from.size());
}

void checkTurntable(const TurntableSettings& t) {
  if (t.frames < 1 || t.frames > 100000) badInput("turntable: --frames must be 1..100000, got " + std::to_string(t.frames));
  if (!(t.fps > 0 && t.fps <= 240)) badInput("turntable: --fps must be in (0, 240]");
  if (!std::isnan(t.elevation) && !(t.elevation >= -90 && t.elevation <= 90))
    badInput("turntable: --elevation must be between -90 and 90 degrees");
  if (!t.png && !t.svg) badInput("turntable: nothing to write (no PNG and no SVG frames)");
}

TurntableResult renderTurntable(Session& session, const Scene& scene, const SceneVolumes& volumes,
                                const TurntableSettings& t, const std::string& dir, int threads) {
  checkTurntable(t);
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) badInput(dir + ": cannot create the turntable folder");

  // With frame = "drawing" every frame keeps the scale that fits the widest one.
  double maxFactor = std::numeric_limits<double>::infinity();
  if (scene.frameDrawing) {
    std::vector<const Swarm*> swarms;
    for (const auto& spec : scene.swarms) swarms.push_back(&spec.swarm);
    for (int k = 0; k < t.frames; ++k) {
      const auto a = turntableAngles(scene, t, k);
      CameraSettings cs = scene.camera;
      cs.azimuthDeg = a[0];
      cs.elevationDeg = a[1];
      const View v = makeView("main", cs, scene.output.page(), volumes.frame(), scene.light);
      const double f = drawingFitFactor(v, swarms);
      if (f > 0) maxFactor = std::min(maxFactor, f);
    }
  }

  const int cores = resolveThreads(threads);
  const View first = frameView(scene, volumes, turntableAngles(scene, t, 0)[0], turntableAngles(scene, t, 0)[1], maxFactor);
  int parallel = t.parallelFrames > 0 ? t.parallelFrames : cores;
  const double budget = double(session.limits().resolved().maxMemory);
  parallel = std::max(1, std::min({parallel, t.frames, int(budget / (2.0 * frameBytes(scene, first)))}));
  const int inner = std::max(1, cores / parallel);

  WriteOptions wo;
  wo.pngDpi = scene.output.dpi;
  wo.limits = session.limits();
  std::vector<std::vector<std::vector<uint32_t>>> marked(size_t(t.frames)), seenFlies(size_t(t.frames));
  std::atomic<int> next{0}, done{0};
  std::mutex progressMutex;
  std::exception_ptr failure;
  std::mutex failureMutex;
  Progress& progress = session.progress();
  progress.begin("turntable: " + std::to_string(t.frames) + " frames");
  const auto framesStart = std::chrono::steady_clock::now();
  auto worker = [&] {
    try {
      for (;;) {
        {
          std::lock_guard<std::mutex> lock(failureMutex);
          if (failure) return;
        }
        const int k = next++;
        if (k >= t.frames) return;
        session.throwIfInterrupted("the turntable");
        const auto a = turntableAngles(scene, t, k);
        const View view = frameView(scene, volumes, a[0], a[1], maxFactor);
        const ViewVisibility seen = sceneVisibility(session, scene, volumes, view, inner);
        const Drawing d = visualise(session, scene, volumes, view, seen);
        marked[size_t(k)] = markedFlies(scene, d);
        auto& vis = seenFlies[size_t(k)];
        vis.resize(scene.swarms.size());
        for (size_t i = 0; i < scene.swarms.size(); ++i)
          for (size_t f = 0; f < seen.labels[i].size(); ++f)
            if (seen.labels[i][f] == 1) vis[i].push_back(uint32_t(f));
        if (t.png) writeDrawing(d, dir + "/" + frameName(k, "png"), wo);
        if (t.svg) writeDrawing(d, dir + "/" + frameName(k, "svg"), wo);
        const int n = ++done;
        std::lock_guard<std::mutex> lock(progressMutex);
        progress.update(double(n) / double(t.frames));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < parallel; ++w) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);

  TurntableResult r;
  r.frames = t.frames;
  r.secondsPerFrame =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - framesStart).count() / double(t.frames);
  progress.end(std::to_string(t.frames) + " frames, " + std::to_string(parallel) + " at a time");
  for (int k = 0; k < t.frames; ++k) {
    if (t.png) r.files.push_back(dir + "/" + frameName(k, "png"));
    if (t.svg) r.files.push_back(dir + "/" + frameName(k, "svg"));
  }
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    r.swarms.push_back(scene.swarms[i].style.name);
    std::vector<double> c;
    for (int k = 0; k + 1 < t.frames; ++k) c.push_back(persistence(marked[size_t(k)][i], marked[size_t(k + 1)][i]));
    r.coherence.push_back(std::move(c));
    std::vector<double> v;
    if (scene.swarms[i].filter.enabled)
      for (int k = 0; k + 1 < t.frames; ++k)
        v.push_back(persistence(seenFlies[size_t(k)][i], seenFlies[size_t(k + 1)][i]));
    r.visibleCoherence.push_back(std::move(v));
  }

  if (t.video) {
    const std::string ffmpeg = findFfmpeg();
    if (!t.png) {
      r.note = "no video: it is made from the PNG frames";
    } else if (ffmpeg.empty()) {
      r.note = "no video: ffmpeg is not on PATH (Debian: apt install ffmpeg)";
    } else {
      session.throwIfInterrupted("the turntable");
      progress.begin("turntable: video");
      encodeMp4(ffmpeg, dir + "/frame_%04d.png", t.fps, dir + "/turntable.mp4");
      progress.end("turntable.mp4");
      r.files.push_back(dir + "/turntable.mp4");
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json j;
  j["frames"] = r.frames;
  j["degrees"] = t.degrees;
  j["fps"] = t.fps;
  j["seconds_per_frame"] = r.secondsPerFrame;
  j["parallel_frames"] = parallel;
  // Per swarm, one number per consecutive pair (null where frame k marks
  // nothing), and their minimum.
  auto table = [&](const std::vector<std::vector<double>>& per, const char* name, const char* minName) {
    j[name] = nlohmann::json::object();
    j[minName] = nlohmann::json::object();
    for (size_t i = 0; i < r.swarms.size(); ++i) {
      if (per[i].empty()) continue;
      nlohmann::json pairs = nlohmann::json::array();
      double lo = 2.0;
      for (double c : per[i]) {
        pairs.push_back(c < 0 ? nlohmann::json(nullptr) : nlohmann::json(c));
        if (c >= 0) lo = std::min(lo, c);
      }
      j[name][r.swarms[i]] = pairs;
      j[minName][r.swarms[i]] = lo <= 1.0 ? nlohmann::json(lo) : nlohmann::json(nullptr);
    }
  };
  table(r.coherence, "coherence", "coherence_min");
  table(r.visibleCoherence, "visible_coherence", "visible_coherence_min");
  if (!r.note.empty()) j["note"] = r.note;
  writeFileAtomically(dir + "/turntable.json", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  r.files.push_back(dir + "/turntable.json");
  return r;
}

}  // namespace vf
