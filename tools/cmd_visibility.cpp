// check-visibility: runs a scene, then for every filtering swarm and view
// compares cone splatting with the ray-cast truth on the meshed iso-surface
// (Embree), printing counts, precision, recall and F1, and optionally a
// picture that colours agreements and both kinds of disagreement.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <memory>
#include <sstream>

#include "output/compose.h"
#include "commands.h"
#include "core/error.h"
#include "core/parallel.h"
#include "json_output.h"
#include "view_specs.h"
#include "view/agreement.h"
#include "view/ray_truth.h"
#include "output/writer.h"

namespace vf::cli {

namespace {

struct CheckArgs {
  RenderArgs run;
  bool json = false;
  std::string png;
  std::vector<std::string> views;
  double toleranceVoxels = kTruthToleranceVoxels;
  std::string truth = "embree";
  // Sweep: every combination overrides the filtering swarms' settings.
  std::vector<double> radii, lengths, slacks, nearFields;
  std::vector<int> resolutions;
  // "" = the scene's own (auto unless it says always), or "auto"/"always"
  // for every filtering swarm. A sweep of cone settings splats always.
  std::string cones;
};

struct Row {
  std::string swarm, view;
  Agreement a;
  double splatSeconds = 0, truthSeconds = 0;
  double radius = 0, length = 0, slack = 0, nearField = 0;
  int width = 0, height = 0;
  bool splatted = false;  // the cones were drawn (conesDecide)
};

struct Setting {
  double radius = 0, length = 0, slack = -1, nearField = -1;
  int resolution = 0;
};


std::string pngFor(const std::string& png, const std::string& view, bool several) {
  if (!several) return png;
  const auto dot = png.find_last_of('.');
  return png.substr(0, dot) + "-" + view + png.substr(dot);
}

// Agreement as ink: both visible dark grey, splat-only (shown but truly
// hidden) red, truth-only (truly visible but dropped) blue.
SwarmMarks agreementMarks(const Swarm& s, const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                          const Camera& cam) {
  const Colour both{0.25, 0.25, 0.25, 1}, extra{0.85, 0.1, 0.1, 1}, missed{0.1, 0.3, 0.95, 1};
  SwarmMarks out;
  out.name = s.name;
  for (size_t i = 0; i < s.size(); ++i) {
    if (labels[i] == kNotDrawn) continue;
    const bool sv = labels[i] == 1, tv = truth[i] != 0;
    if (!sv && !tv) continue;
    const auto q = cam.project(Vec3d(s.position[i]));
    const bool wrong = sv != tv;
    // Disagreements are put nearest, so composition paints them on top and a
    // few stand out among many agreements.
    out.marks.dot(float(q.x), float(q.y), wrong ? 0.9f : 0.45f, sv && tv ? both : sv ? extra : missed,
                  wrong ? -1e30f : float(q.depth));
  }
  return out;
}

void validateArgs(const CheckArgs& a) {
  if (!a.png.empty() && !isDrawingFormat(a.png)) badInput(a.png, "--png must name a .png, .svg or .pdf file");
  if (!(a.toleranceVoxels >= 0) || !std::isfinite(a.toleranceVoxels)) badInput("--tolerance must be a finite, non-negative number of voxels");
  if (a.truth != "embree" && a.truth != "trilinear")
    badInput("--truth must be \"embree\" or \"trilinear\", got \"" + a.truth + "\"");
  const bool sweeping = a.radii.size() > 1 || a.lengths.size() > 1 || a.slacks.size() > 1 || a.nearFields.size() > 1 ||
                        a.resolutions.size() > 1;
  if (sweeping && !a.png.empty())
    badInput("--png draws one setting: give at most one value each to --radius, --length, --slack, --near-field, --resolution");
  for (double r : a.radii)
    if (!(r > 0)) badInput("--radius: cone radii must be positive");
  for (double l : a.lengths)
    if (!(l > 0)) badInput("--length: cone lengths must be positive");
  for (double sl : a.slacks)
    if (!(sl >= 0)) badInput("--slack: depth slacks must not be negative");
  for (double nf : a.nearFields)
    if (!(nf >= 0)) badInput("--near-field: near-field lengths must be non-negative numbers of voxels, or inf");
  for (int res : a.resolutions)
    if (res < 16 || res > 16384) badInput("--resolution: ID-buffer sizes must be 16..16384 pixels");
}

// The swarms compared with the truth: every filtering one, all in one group,
// since the truth is one ray-cast scene and the splatting one shared buffer.
std::vector<size_t> filteringSwarms(const Scene& scene) {
  std::vector<size_t> filtering;
  for (size_t i = 0; i < scene.swarms.size(); ++i)
    if (scene.swarms[i].filter.enabled) filtering.push_back(i);
  if (filtering.empty())
    badInput(scene.file + ": no swarm filters: check-visibility compares filter = true swarms with the truth");
  for (size_t i : filtering)
    if (scene.swarms[i].filter.group != scene.swarms[filtering.front()].filter.group)
      badInput(scene.file + ": swarms \"" + scene.swarms[filtering.front()].style.name + "\" and \"" +
               scene.swarms[i].style.name + "\" filter in different groups; check-visibility compares one "
               "shared ID buffer with one ray-cast scene: set filter = false on the swarms of the other groups");
  return filtering;
}

// The distinct iso-values of the filtering swarms, the surfaces to mesh.
std::vector<double> truthIsos(const Scene& scene, const std::vector<size_t>& filtering) {
  std::vector<double> isos;
  for (size_t i : filtering) {
    const double iso = scene.swarms[i].swarm.isoNormalised;
    if (iso < 0)
      badInput(scene.file + ": swarm \"" + scene.swarms[i].style.name +
               "\" has no iso-value to mesh (it was not located by InitIsoBruteforce or FindIsoHillclimber)");
    if (std::find(isos.begin(), isos.end(), iso) == isos.end()) isos.push_back(iso);
  }
  return isos;
}

// The sweep's combinations; zero (or -1 where zero is a setting) keeps the
// scene's own value.
std::vector<Setting> sweepSettings(const CheckArgs& a) {
  std::vector<Setting> settings;
  for (double r : a.radii.empty() ? std::vector<double>{0} : a.radii)
    for (double l : a.lengths.empty() ? std::vector<double>{0} : a.lengths)
      for (double sl : a.slacks.empty() ? std::vector<double>{-1} : a.slacks)
        for (double nf : a.nearFields.empty() ? std::vector<double>{-1} : a.nearFields)
          for (int res : a.resolutions.empty() ? std::vector<int>{0} : a.resolutions)
            settings.push_back({r, l, sl, nf, res});
  return settings;
}

// What one view compares: the scene's swarms, the filtering ones among
// them, the truth and its rays.
struct ViewCheck {
  const CheckArgs& a;
  const Scene& scene;
  const Volume& volume;
  const std::vector<size_t>& filtering;
  const IsoSurfaceTruth& truth;
  const TruthRays& rays;
  int threads;
  bool severalViews;
  Session& session;
};

// One setting of the sweep in one view: its splatting against the truth
// (cast on the first setting, since front-facing flies on the page do not
// depend on the cones), a row a filtering swarm, and the picture when asked.
void checkSetting(const ViewCheck& c, const View& view, const Setting& set,
                  std::vector<std::vector<uint8_t>>& truthVisible, std::vector<Row>& rows) {
  // Each combination splats with its own copies of the settings; the scene
  // stays as written.
  std::vector<const Swarm*> swarms;
  std::vector<FilterSettings> filters;
  const bool sweepsCones = !c.a.radii.empty() || !c.a.lengths.empty() || !c.a.slacks.empty() || !c.a.resolutions.empty();
  for (const auto& spec : c.scene.swarms) {
    swarms.push_back(&spec.swarm);
    FilterSettings f = spec.filter;
    if (set.radius > 0) f.radius = set.radius;
    if (set.length > 0) f.length = set.length;
    if (set.slack >= 0) f.slack = set.slack;
    if (set.nearField >= 0) f.nearField = set.nearField;
    if (c.a.cones == "always" || (c.a.cones.empty() && sweepsCones)) f.cones = FilterSettings::Cones::Always;
    if (c.a.cones == "auto") f.cones = FilterSettings::Cones::Auto;
    filters.push_back(f);
  }
  const bool splatted = conesDecide(swarms, filters, {&c.volume, &c.session});
  BufferSettings buffer = c.scene.visibility;
  if (set.resolution > 0) buffer.resolution = set.resolution;
  const ViewVisibility seen = computeVisibility(swarms, filters, view, buffer, c.threads, {&c.volume, &c.session});
  std::vector<SwarmMarks> picture;
  for (size_t i : c.filtering) {
    const auto& spec = c.scene.swarms[i];
    const auto start = Clock::now();
    if (truthVisible[i].empty())
      truthVisible[i] = c.truth.visible(spec.swarm.position, truthCandidates(seen.labels[i]), view.camera, c.rays,
                                        c.threads);
    Row r{spec.style.name, view.name, compareVisibility(seen.labels[i], truthVisible[i]), seen.seconds,
          std::chrono::duration<double>(Clock::now() - start).count(), filters[i].radius, filters[i].length,
          filters[i].slack, filters[i].nearField, seen.width, seen.height, splatted};
    rows.push_back(r);
    if (!c.a.png.empty()) picture.push_back(agreementMarks(spec.swarm, seen.labels[i], truthVisible[i], view.camera));
  }
  if (!c.a.png.empty()) {
    Composition comp;
    comp.width = view.page.width;
    comp.height = view.page.height;
    comp.clip = view.page.printable();
    writeDrawing(compose(picture, comp), pngFor(c.a.png, view.name, c.severalViews), {view.page.dpi});
  }
}

void printRows(const CheckArgs& a, const Scene& scene, const IsoSurfaceTruth& truth, const std::vector<Row>& rows) {
  if (a.json) {
    Json j;
    j["scene"] = scene.file;
    j["truth"] = a.truth;
    j["tolerance_voxels"] = a.toleranceVoxels;
    j["triangles"] = truth.triangleCount();
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"swarm", r.swarm}, {"view", r.view}, {"front_facing", r.a.frontFacing},
                           {"visible_splat", r.a.visibleSplat}, {"visible_truth", r.a.visibleTruth},
                           {"agree_visible", r.a.both}, {"precision", r.a.precision()}, {"recall", r.a.recall()},
                           {"f1", r.a.f1()}, {"radius", r.radius}, {"length", r.length}, {"slack", r.slack},
                           {"near_field", r.nearField}, {"cones", r.splatted},
                           {"buffer_width", r.width}, {"buffer_height", r.height}, {"splat_s", r.splatSeconds},
                           {"truth_rays_s", r.truthSeconds}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("%-12s %-16s %12s %13s %13s %9s %7s %7s %6s %6s %6s %5s %9s %5s\n", "swarm", "view", "front_facing",
              "visible_splat", "visible_truth", "precision", "recall", "f1", "radius", "length", "slack", "near",
              "buffer", "cones");
  for (const Row& r : rows)
    std::printf("%-12s %-16s %12zu %13zu %13zu %9.4f %7.4f %7.4f %6g %6g %6g %5g %4dx%-4d %5s\n", r.swarm.c_str(),
                r.view.c_str(), r.a.frontFacing, r.a.visibleSplat, r.a.visibleTruth, r.a.precision(), r.a.recall(),
                r.a.f1(), r.radius, r.length, r.slack, r.nearField, r.width, r.height, r.splatted ? "yes" : "no");
  if (a.truth == "embree")
    std::printf("(truth: the trilinear field for %g voxels, then Embree rays on the meshed iso-surfaces;",
                kTruthNearFieldVoxels);
  else
    std::printf("(truth: the trilinear field along the whole line of sight;");
  std::printf(" own material ignored within %g voxels; radius, length and slack in particle spacings, near field in voxels;"
              " cones: whether they were splatted, or the walk alone decided)\n",
              a.toleranceVoxels);
}

void checkVisibility(const CheckArgs& a, const Common& common) {
  validateArgs(a);
  Scene scene = parseSceneFile(a.run.scene, common.session.limits());
  const std::vector<size_t> filtering = filteringSwarms(scene);
  Session& session = common.session;
  Progress& progress = session.progress();
  progress.setQuiet(common.quiet);
  RunOptions opt = toRunOptions(a.run);
  const int threads = resolveThreads(opt.threads);
  const SceneVolumes volumes = loadSceneVolumes(session, scene, threads);
  // The truth meshes one volume's iso-surfaces: the first, which every
  // filtering swarm must then live on.
  for (size_t i : filtering)
    if (scene.swarms[i].volumeIndex != 0)
      badInput(scene.swarms[i].site + ": check-visibility compares swarms of the first volume (\"" +
               scene.volumes.front().name + "\"); this one lives on \"" +
               scene.volumes[size_t(scene.swarms[i].volumeIndex)].name + "\"");
  const Volume& volume = volumes.frame();
  runScripts(session, scene, volumes, opt);

  const std::vector<double> isos = truthIsos(scene, filtering);
  progress.begin("mesh + BVH");
  IsoSurfaceTruth truth(session, volume, isos, threads);
  progress.end(std::to_string(truth.triangleCount()) + " triangles");
  TruthRays rays = defaultTruthRays(volume);
  rays.tolerance = a.toleranceVoxels * volume.meanVoxelInWindow();
  if (a.truth == "trilinear") rays.nearField = std::numeric_limits<double>::infinity();

  std::vector<CameraSettings> cams;
  for (const auto& v : a.views) cams.push_back(parseViewSpec(v, scene.camera));
  if (cams.empty()) cams.push_back(scene.camera);
  const std::vector<Setting> settings = sweepSettings(a);
  const ViewCheck check{a, scene, volume, filtering, truth, rays, threads, cams.size() > 1, session};
  std::vector<Row> rows;
  for (const auto& cs : cams) {
    const View view = makeView(viewName(cs), cs, scene.output.page(), volume);
    progress.begin("view " + view.name);
    std::vector<std::vector<uint8_t>> truthVisible(scene.swarms.size());
    for (const Setting& set : settings) checkSetting(check, view, set, truthVisible, rows);
    progress.end("done");
  }
  printRows(a, scene, truth, rows);
}

}  // namespace

void addCheckVisibility(CLI::App& app, Common& common) {
  auto a = std::make_shared<CheckArgs>();
  auto* c = app.add_subcommand("check-visibility",
                               "compare cone-splat hidden-surface removal with Embree ray casts on the meshed surface");
  c->add_option("SCENE", a->run.scene, "scene file (.toml) with at least one filter = true swarm")->required();
  c->add_flag("--json", a->json, "machine-readable output");
  c->add_option("--png", a->png, "also write a picture: agreements grey, splat-only red, truth-only blue "
                                 "(one file per view, suffixed with the view)");
  c->add_option("--views", a->views, "views AZIMUTH[:ELEVATION] replacing the scene camera's angles, e.g. 0:0 90:20");
  c->add_option("--tolerance", a->toleranceVoxels, "the fly's own material this close along its ray (voxels) does not hide it")
      ->capture_default_str();
  c->add_option("--truth", a->truth, "embree: trilinear near field, then Embree on the meshed surface; "
                                     "trilinear: the trilinear field along the whole line of sight")
      ->capture_default_str();
  c->add_option("--radius", a->radii, "sweep: cone radii (particle spacings) replacing the swarms' own");
  c->add_option("--length", a->lengths, "sweep: cone lengths (particle spacings)");
  c->add_option("--slack", a->slacks, "sweep: depth slacks (particle spacings)");
  c->add_option("--near-field", a->nearFields, "sweep: near-field check lengths (voxels; inf = the whole line of sight, 0 = cones alone)");
  c->add_option("--resolution", a->resolutions, "sweep: ID-buffer sizes (pixels along the page's longer side)");
  c->add_option("--cones", a->cones, "auto: cones only where they decide what the walk does not; always: splat them too "
                                     "(default: the scene's, always when sweeping --radius, --length, --slack or --resolution)")
      ->check(CLI::IsMember({"auto", "always"}));
  addComputeOptions(c, a->run, common.session);
  c->callback([a, &common] { checkVisibility(*a, common); });
}

}  // namespace vf::cli
