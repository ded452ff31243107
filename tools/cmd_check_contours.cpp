// check-contours: runs a scene, then for every contour swarm and view
// measures the strokes the renderer draws against the visible occluding
// contours of the swarm's meshed iso-surface, found by Embree primary rays
// (view/contour_truth.h): precision, recall and F1 within a pixel
// tolerance, the paths and their lengths, and optionally a picture of where
// they disagree (docs/contours.md).
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <sstream>

#include "commands.h"
#include "core/error.h"
#include "core/parallel.h"
#include "json_output.h"
#include "view_specs.h"
#include "output/output_file.h"
#include "particles/domain.h"
#include "view/contour_truth.h"
#include "view/ray_truth.h"

namespace vf::cli {

namespace {

// The visualisers whose strokes are occluding contours.
const char* const kContourVisualisers[] = {"SilhouetteFollow", "SilhouetteIsodepth"};

struct ContourArgs {
  RenderArgs run;
  bool json = false;
  std::string png;
  std::vector<std::string> views, swarms;
  int raster = 700;
  int supersample = 3;
  double tolerance = 2.0;
};

struct Row {
  std::string swarm, visualiser, view;
  ContourAgreement a;
  PathLengths paths;
  size_t triangles = 0;
  double truthSeconds = 0, drawSeconds = 0, meshSeconds = 0;
};


bool endsWithPng(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".png";
}

// A swarm's name as a file-name part: letters, digits, '-' and '_' kept.
std::string fileSafe(const std::string& s) {
  std::string out;
  for (char ch : s) out += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' ? ch : '_';
  return out.empty() ? "swarm" : out;
}

// x.png, or x-VIEW.png / x-SWARM.png / x-VIEW-SWARM.png when there are
// several views or swarms.
std::string pngFor(const std::string& png, const std::string& view, const std::string& swarm, bool severalViews,
                   bool severalSwarms) {
  std::string suffix;
  if (severalViews) suffix += "-" + view;
  if (severalSwarms) suffix += "-" + fileSafe(swarm);
  return png.substr(0, png.size() - 4) + suffix + png.substr(png.size() - 4);
}

void validateArgs(const ContourArgs& a) {
  if (!a.png.empty() && !endsWithPng(a.png)) badInput(a.png, "--png must name a .png file");
  if (a.raster < 16 || a.raster > 16384) badInput("--raster: give 16..16384 pixels along the page's longer side");
  if (a.supersample < 1 || a.supersample > 8) badInput("--supersample: give 1..8 rays per pixel along each side");
  if (double(a.raster) * a.supersample > 16384) badInput("--raster x --supersample: at most 16384 rays along the page's longer side");
  if (!(a.tolerance >= 0) || !std::isfinite(a.tolerance))
    badInput("--tolerance must be a finite, non-negative number of pixels");
}

bool isContourVisualiser(const std::string& type) {
  for (const char* t : kContourVisualisers)
    if (type == t) return true;
  return false;
}

// The swarms measured: those named by --swarm, else every contour one.
std::vector<size_t> contourSwarms(const Scene& scene, const std::vector<std::string>& names) {
  std::vector<size_t> out;
  if (!names.empty()) {
    for (const auto& n : names) {
      size_t i = 0;
      while (i < scene.swarms.size() && scene.swarms[i].style.name != n) ++i;
      if (i == scene.swarms.size()) {
        std::string known;
        for (const auto& s : scene.swarms) known += (known.empty() ? "" : ", ") + s.style.name;
        badInput(scene.file + ": --swarm: no swarm \"" + n + "\" (the scene has " + known + ")");
      }
      if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
    }
    return out;
  }
  for (size_t i = 0; i < scene.swarms.size(); ++i)
    if (isContourVisualiser(scene.swarms[i].visualiserType)) out.push_back(i);
  if (out.empty())
    badInput(scene.file + ": no swarm draws contours (SilhouetteFollow, SilhouetteIsodepth); name one with --swarm");
  return out;
}

// The centre lines of a swarm's strokes in a composed drawing, moved back
// from the page to the camera's page (the printable box) the truth uses.
std::vector<ContourPolyline> swarmStrokes(const Drawing& d, size_t layer) {
  std::vector<ContourPolyline> out;
  for (const Mark& m : d.marks.marks) {
    if (m.layer != layer || m.kind != Mark::Kind::Stroke) continue;
    ContourPolyline line;
    for (uint32_t k = 0; k < m.count; ++k) {
      const PagePoint& p = d.marks.point(m, k);
      line.push_back({float(double(p[0]) - d.clip.x), float(double(p[1]) - d.clip.y)});
    }
    out.push_back(std::move(line));
  }
  return out;
}

// The picture as an 8-bit RGB PNG, written as every output is (atomically).
void writeRgbPng(const std::string& path, const std::vector<uint8_t>& rgb, const ContourGrid& g) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, g.width, g.height);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    internalError(path + ": cannot make a " + std::to_string(g.width) + "x" + std::to_string(g.height) + " image");
  }
  cairo_surface_flush(s);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int v = 0; v < g.height; ++v) {
    auto* row = reinterpret_cast<uint32_t*>(data + size_t(v) * size_t(stride));
    for (int u = 0; u < g.width; ++u) {
      const uint8_t* p = &rgb[3 * (size_t(v) * size_t(g.width) + size_t(u))];
      row[u] = (uint32_t(p[0]) << 16) | (uint32_t(p[1]) << 8) | uint32_t(p[2]);
    }
  }
  cairo_surface_mark_dirty(s);
  try {
    writeOutputFile(path, [&](const std::string& temp) {
      const cairo_status_t st = cairo_surface_write_to_png(s, temp.c_str());
      if (st != CAIRO_STATUS_SUCCESS) badInput(path, std::string("cannot write the PNG: ") + cairo_status_to_string(st));
    });
  } catch (...) {
    cairo_surface_destroy(s);
    throw;
  }
  cairo_surface_destroy(s);
}

void printRows(const ContourArgs& a, const Scene& scene, const std::vector<Row>& rows, const ContourGrid& g) {
  if (a.json) {
    Json j;
    j["scene"] = scene.file;
    j["raster_width"] = g.width;
    j["raster_height"] = g.height;
    j["supersample"] = a.supersample;
    j["pixel_mm"] = g.pixel * 25.4 / 72.0;
    j["tolerance_px"] = a.tolerance;
    j["grazing"] = kContourGrazing;
    j["min_jump_voxels"] = kContourMinJumpVoxels;
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"swarm", r.swarm}, {"visualiser", r.visualiser}, {"view", r.view},
                           {"precision", r.a.precision()}, {"recall", r.a.recall()}, {"f1", r.a.f1()},
                           {"drawn_px", r.a.drawn}, {"truth_px", r.a.truth}, {"drawn_near_truth", r.a.drawnNearTruth},
                           {"truth_near_drawn", r.a.truthNearDrawn}, {"paths", r.paths.paths},
                           {"median_path_mm", r.paths.medianMm}, {"total_mm", r.paths.totalMm},
                           {"triangles", r.triangles}, {"mesh_s", r.meshSeconds}, {"truth_s", r.truthSeconds},
                           {"draw_s", r.drawSeconds}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("%-12s %-16s %9s %7s %7s %8s %8s %6s %9s %9s %8s %7s\n", "swarm", "view", "precision", "recall", "f1",
              "drawn_px", "truth_px", "paths", "median_mm", "total_mm", "truth_s", "draw_s");
  for (const Row& r : rows)
    std::printf("%-12s %-16s %9.4f %7.4f %7.4f %8zu %8zu %6zu %9.2f %9.1f %8.3f %7.3f\n", r.swarm.c_str(),
                r.view.c_str(), r.a.precision(), r.a.recall(), r.a.f1(), r.a.drawn, r.a.truth, r.paths.paths,
                r.paths.medianMm, r.paths.totalMm, r.truthSeconds, r.drawSeconds);
  std::printf("(truth: visible occluding contours of each swarm's meshed iso-surface on a %dx%d raster of %.3f mm "
              "pixels, %dx%d rays a pixel; depth jumps beyond a |n.e| = %g slope or %g voxel; within %g px; draw_s is "
              "the view's visibility and visualisation of every swarm)\n",
              g.width, g.height, g.pixel * 25.4 / 72.0, a.supersample, a.supersample, kContourGrazing,
              kContourMinJumpVoxels, a.tolerance);
}

// One meshed surface per (volume, iso-value), shared by the swarms on it
// (a deque: references to earlier ones stay valid as more are made).
struct TruthSurface {
  int volumeIndex;
  double iso;
  std::unique_ptr<IsoSurfaceTruth> truth;
};

void checkContours(const ContourArgs& a, const Common& common) {
  validateArgs(a);
  Session& session = common.session;
  Scene scene = parseSceneFile(a.run.scene, session.limits(), a.run.set);
  const std::vector<size_t> measured = contourSwarms(scene, a.swarms);
  std::vector<CameraSettings> cams;
  for (const auto& v : a.views) cams.push_back(parseViewSpec(v, scene.camera));
  if (cams.empty()) cams.push_back(scene.camera);
  const bool severalViews = cams.size() > 1, severalSwarms = measured.size() > 1;
  // Every picture's name is known now: refuse one that is an input before the work.
  if (!a.png.empty()) {
    std::vector<std::string> inputs;
    for (const auto& v : scene.volumes) {
      if (!v.file.empty()) inputs.push_back(v.file);
      if (!v.labelsFile.empty()) inputs.push_back(v.labelsFile);
    }
    inputs.push_back(scene.file);
    for (const auto& cs : cams)
      for (size_t i : measured)
        refuseOverwritingInputs(pngFor(a.png, viewName(cs), scene.swarms[i].style.name, severalViews, severalSwarms),
                                inputs);
  }
  Progress& progress = session.progress();
  progress.setQuiet(common.quiet);
  RunOptions opt = toRunOptions(a.run);
  const int threads = resolveThreads(opt.threads);
  const SceneVolumes volumes = loadSceneVolumes(session, scene, threads);
  runScripts(session, scene, volumes, opt);

  std::deque<TruthSurface> surfaces;
  auto surfaceOf = [&](const SwarmSpec& spec) -> TruthSurface& {
    if (spec.swarm.isoNormalised < 0)
      badInput(spec.site + ": no iso-value to mesh (it was not located by InitIsoBruteforce or FindIsoHillclimber)");
    for (auto& s : surfaces)
      if (s.volumeIndex == spec.volumeIndex && s.iso == spec.swarm.isoNormalised) return s;
    progress.begin(spec.style.name + ": mesh + BVH");
    auto t = std::make_unique<IsoSurfaceTruth>(session, volumes.of(spec), std::vector<double>{spec.swarm.isoNormalised},
                                               threads);
    progress.end(std::to_string(t->triangleCount()) + " triangles");
    surfaces.push_back({spec.volumeIndex, spec.swarm.isoNormalised, std::move(t)});
    return surfaces.back();
  };
  for (size_t i : measured) surfaceOf(scene.swarms[i]);

  std::vector<Row> rows;
  ContourGrid grid;
  for (const auto& cs : cams) {
    View view = sceneViewFrom(scene, volumes, cs);
    view.name = a.views.empty() ? "camera" : viewName(cs);
    grid = contourGrid(view.camera, a.raster);
    session.limits().checkMemory("check-contours: a " + std::to_string(grid.width) + "x" +
                                     std::to_string(grid.height) + " raster",
                                 double(grid.size()) * 40.0 * a.supersample * a.supersample, "a smaller --raster or --supersample");
    // The drawing exactly as render makes it: visibility, then every
    // swarm's visualiser, composed.
    progress.begin("view " + view.name + ": draw");
    const auto d0 = Clock::now();
    const Drawing drawing = renderView(session, scene, volumes, view, threads);
    const double drawSeconds = std::chrono::duration<double>(Clock::now() - d0).count();
    progress.end(std::to_string(drawing.markCount()) + " marks");
    for (size_t i : measured) {
      const SwarmSpec& spec = scene.swarms[i];
      session.throwIfInterrupted("check-contours");
      const TruthSurface& surface = surfaceOf(spec);
      const Volume& volume = volumes.of(spec);
      progress.begin("view " + view.name + ": " + spec.style.name + " truth");
      const auto t0 = Clock::now();
      std::function<bool(const Vec3d&)> keep;
      if (spec.domain) {
        const FlyDomain* dom = spec.domain.get();
        keep = [dom](const Vec3d& w) { return dom->contains(w); };
      }
      const ContourGrid fine = contourGrid(view.camera, a.raster * a.supersample);
      const auto hits = surface.truth->primaryHits(view.camera, fine.width, fine.height, fine.pixel, keep, threads);
      const std::vector<uint8_t> truth =
          coarsenContours(truthContours(hits, fine, view.camera, volume.meanVoxelInWindow()), fine, grid);
      const double truthSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
      // Layers are the scene's swarms in order (output/compose.h).
      const std::vector<ContourPolyline> strokes = swarmStrokes(drawing, i);
      const std::vector<uint8_t> drawn = rasterisePolylines(strokes, grid);
      Row r;
      r.swarm = spec.style.name;
      r.visualiser = spec.visualiserType;
      r.view = view.name;
      r.a = compareContours(drawn, truth, grid, a.tolerance);
      r.paths = pathLengths(strokes);
      r.triangles = surface.truth->triangleCount();
      r.meshSeconds = surface.truth->meshSeconds() + surface.truth->bvhSeconds();
      r.truthSeconds = truthSeconds;
      r.drawSeconds = drawSeconds;
      progress.end(std::to_string(r.a.truth) + " truth px, " + std::to_string(r.a.drawn) + " drawn px");
      if (!a.png.empty())
        writeRgbPng(pngFor(a.png, view.name, spec.style.name, severalViews, severalSwarms),
                    disagreementImage(drawn, truth, grid, a.tolerance), grid);
      rows.push_back(std::move(r));
    }
  }
  printRows(a, scene, rows, grid);
}

}  // namespace

void addCheckContours(CLI::App& app, Common& common) {
  auto a = std::make_shared<ContourArgs>();
  auto* c = app.add_subcommand("check-contours",
                               "measure contour strokes against the visible occluding contours of the meshed surface "
                               "(Embree primary rays)");
  c->add_option("SCENE", a->run.scene, "scene file (.toml) with a SilhouetteFollow or SilhouetteIsodepth swarm")
      ->required();
  c->add_flag("--json", a->json, "machine-readable output");
  c->add_option("--png", a->png, "also write where they disagree: agreed strokes black, strokes with no contour "
                                 "near red, contours with no stroke near blue (one file per view and swarm, "
                                 "suffixed -VIEW and -SWARM when there are several)");
  c->add_option("--views", a->views, "views AZIMUTH[:ELEVATION] replacing the scene camera's angles, e.g. 0:0 90:20");
  c->add_option("--swarm", a->swarms, "measure these swarms (by name) instead of every contour swarm");
  c->add_option("--raster", a->raster, "raster pixels along the page's longer side")->capture_default_str();
  c->add_option("--supersample", a->supersample, "truth rays per raster pixel along each side (N x N), so contours of features thinner than a pixel are seen")->capture_default_str();
  c->add_option("--tolerance", a->tolerance, "a pixel this close (pixels, Euclidean) to the other raster agrees")
      ->capture_default_str();
  c->add_option("--set", a->run.set, "override a scene key, KEY.PATH=VALUE (TOML value); repeatable");
  addComputeOptions(c, a->run, common.session);
  c->callback([a, &common] { checkContours(*a, common); });
}

}  // namespace vf::cli
