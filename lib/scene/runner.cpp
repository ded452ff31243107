#include "scene/runner.h"
#include "scene/empty_drawing.h"

#include <algorithm>

#include <cmath>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/limits.h"
#include "core/session.h"
#include "core/parallel.h"
#include "output/compose.h"
#include "volume/loaders/loaders.h"
#include "scene/swarm_domains.h"
#include "scene/clip_drawing.h"
#include "view/trilinear_ray.h"
#include "output/output_file.h"
#include "output/ply_writer.h"
#include "output/writer.h"

namespace vf {

namespace {

// A swarm whose script made no flies draws nothing; unless the scene says
// that is fine, it is almost always an iso-value no surface crosses or a
// step coarser than the object.
void refuseEmpty(const SwarmSpec& spec, const Volume& volume) {
  if (spec.swarm.size() > 0 || spec.allowEmpty) return;
  std::ostringstream o;
  o << spec.site << ": its script made no flies";
  const auto range = volume.rawRange();
  if (spec.swarm.isoNormalised >= 0) {
    const double raw = volume.toRaw(spec.swarm.isoNormalised);
    o << " (iso-value " << raw << " raw = " << spec.swarm.isoNormalised << " normalised; data range " << range[0]
      << ".." << range[1] << " of " << volume.source();
    if (spec.swarm.locationStep > 0) o << "; step " << spec.swarm.locationStep;
    o << "): pick an iso-value where a surface lies (`volumeflies info` suggests some)"
      << (spec.swarm.locationStep > 0 ? " or a smaller step" : "");
  } else {
    o << " (data range " << range[0] << ".." << range[1] << " of " << volume.source() << ")";
  }
  o << ", or set allow_empty = true in the swarm";
  badInput(o.str());
}

View volumeFramedView(const Scene& scene, const Volume& frame) {
  return makeView("main", scene.camera, scene.output.page(), frame, scene.light);
}

}  // namespace

void runScripts(Session& session, Scene& scene, const SceneVolumes& volumes, const RunOptions& opt) {
  Progress& progress = session.progress();
  const ResourceLimits& limits = session.limits();
  progress.begin("prepare scene");
  // The domains first: a swarm with a region checks its limits, and
  // locates, within the region's box alone.
  const auto domains = swarmDomains(scene, volumes, limits.resolved());
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    scene.swarms[i].domain = domains[i];
    scene.swarms[i].within = swarmWindowBox(domains[i].get(), volumes.frame());
  }
  prepareScene(scene, volumes, limits);
  applyLabelColours(scene, volumes);
  progress.end(std::to_string(scene.swarms.size()) + " swarm(s)");
  // Page lengths (step_mm, spacing_mm, sigma_mm) are measured in the view
  // framed on the first volume, before any fly exists (also with frame =
  // "drawing", which needs the flies): mm = window units · scale · 25.4/72.
  const double mmPerUnit = pageMmPerUnit(scene, volumes);
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    auto& spec = scene.swarms[i];
    const Volume& volume = volumes.of(spec);
    RunContext ctx{session, volume};
    ctx.seed = opt.seed ? *opt.seed : scene.seed;
    ctx.threads = resolveThreads(opt.threads);
    ctx.backend = opt.backend;
    ctx.device = opt.device;
    ctx.pageMmPerUnit = mmPerUnit;
    ctx.swarmIndex = i;
    ctx.within = spec.within;
    ctx.domain = spec.domain.get();
    const size_t from = opt.resume ? std::min(opt.resume(i, spec), spec.script.size()) : 0;
    if (spec.copyOf >= 0 && from == 0) {
      // Scripts run in scene order, so the source's flies are final here.
      limits.checkMemory(spec.site + ": copy_of", double(scene.swarms[size_t(spec.copyOf)].swarm.size()) * kBytesPerFly, "");
      spec.swarm = scene.swarms[size_t(spec.copyOf)].swarm;
      spec.swarm.name = spec.style.name;
      progress.begin(spec.style.name + ": copy of " + scene.swarms[size_t(spec.copyOf)].style.name);
      if (spec.domain) keepInside(spec.swarm, *spec.domain);
      progress.end(std::to_string(spec.swarm.size()) + " flies");
    }
    // A behaviour that moves flies along the surface gets back a fly it
    // pushed out of the domain; any other step's flies outside are removed.
    std::vector<Vec3f> before, beforeNormals;
    auto runStep = [&](Behaviour& b, bool first) {
      const bool revert = spec.domain && b.movesAlongSurface();
      if (revert) {
        before = spec.swarm.position;
        beforeNormals = spec.swarm.normal;
      }
      if (first) b.init(spec.swarm, ctx);
      else b.step(spec.swarm, ctx);
      if (spec.domain) keepInside(spec.swarm, *spec.domain, revert ? &before : nullptr, revert ? &beforeNormals : nullptr);
    };
    for (size_t k = from; k < spec.script.size(); ++k) {
      auto& step = spec.script[k];
      progress.begin(spec.style.name + ": " + step.type);
      session.throwIfInterrupted("the scripts");
      runStep(*step.behaviour, true);
      while (!step.behaviour->done()) {
        runStep(*step.behaviour, false);
        session.throwIfInterrupted("the scripts");
        progress.update(step.behaviour->fractionDone());
      }
      std::string r = step.behaviour->report();
      progress.end(r.empty() ? std::to_string(spec.swarm.size()) + " flies" : r);
      limits.checkParticles(spec.site + " script step " + std::to_string(k + 1) + " (" + step.type + ")",
                     double(spec.swarm.size()), "");
      if (opt.afterStep) opt.afterStep(spec, k);
    }
    refuseEmpty(spec, volume);
  }
}

double pageMmPerUnit(const Scene& scene, const SceneVolumes& volumes) {
  return volumeFramedView(scene, volumes.frame()).camera.scale() * 25.4 / 72.0;
}

View sceneViewFrom(const Scene& scene, const SceneVolumes& volumes, const CameraSettings& camera, double maxFit) {
  View view = makeView("main", camera, scene.output.page(), volumes.frame(), scene.light);
  if (scene.frameDrawing) {
    std::vector<const Swarm*> swarms;
    for (const auto& spec : scene.swarms) swarms.push_back(&spec.swarm);
    fitToDrawing(view, swarms, maxFit);
    if (!scene.annotations.labels.empty()) reserveLabelRoom(view, scene.annotations, volumes.frame(), swarms);
  }
  return view;
}

std::vector<View> sceneViews(const Scene& scene, const SceneVolumes& volumes) {
  return {sceneViewFrom(scene, volumes, scene.camera)};
}

ViewVisibility sceneVisibility(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view,
                               int threads) {
  std::vector<const Swarm*> swarms;
  std::vector<std::string> groups;
  SwarmSurfaces surfaces(nullptr, &session);
  for (const auto& spec : scene.swarms) {
    surfaces.perSwarm.push_back(&volumes.of(spec));
    surfaces.domains.push_back(spec.domain.get());
    swarms.push_back(&spec.swarm);
    if (spec.filter.enabled && std::find(groups.begin(), groups.end(), spec.filter.group) == groups.end())
      groups.push_back(spec.filter.group);
  }
  // One ID buffer per filter group; swarms outside the group take no part.
  ViewVisibility out;
  out.labels.resize(swarms.size());
  out.cones.resize(swarms.size());
  out.spacings.assign(swarms.size(), 0.0);
  out.depths.resize(swarms.size());
  // A copy that kept its source's flies unchanged and filters with it would
  // only lose every depth tie to its source; it sees what its source sees.
  auto ridesOnSource = [&](const SwarmSpec& spec) {
    if (spec.copyOf < 0 || !spec.script.empty() || !spec.filter.enabled) return false;
    const FilterSettings& src = scene.swarms[size_t(spec.copyOf)].filter;
    return src.enabled && src.group == spec.filter.group;
  };
  if (!groups.empty()) {
    // Cones splat into 8 bytes per pixel, read back as 8 more; each peeling
    // layer repeats the pass. The automatic resolution may grow up to
    // kMaxAutoBuffer, so check the larger of the two.
    std::array<int, 2> px = bufferSize(scene.visibility, view, 0.0);
    double across = std::max(px[0], px[1]);
    if (scene.visibility.resolution == 0) across = std::max(across, double(kMaxAutoBuffer));
    // Contour visualisers keep the first pass's depths: 4 bytes more a pixel.
    bool depths = false;
    for (const auto& spec : scene.swarms) depths = depths || (spec.visualiser && spec.visualiser->testsPointsInView());
    const double bytes = across * across * (depths ? 20.0 : 16.0);
    std::ostringstream what;
    what << scene.file << ": [visibility] ID buffer of up to " << int(across) << "x" << int(across) << " pixels";
    session.limits().checkMemory(what.str(), bytes, "a smaller [visibility] resolution or oversample, or a lower [output] dpi");
  }
  for (const auto& g : groups) {
    session.throwIfInterrupted("visibility");
    std::vector<FilterSettings> filters;
    for (const auto& spec : scene.swarms) {
      filters.push_back(spec.filter);
      filters.back().enabled = spec.filter.enabled && spec.filter.group == g && !ridesOnSource(spec);
      filters.back().keepDepths = spec.visualiser && spec.visualiser->testsPointsInView();
    }
    ViewVisibility part = computeVisibility(swarms, filters, view, scene.visibility, resolveThreads(threads), surfaces);
    for (size_t i = 0; i < swarms.size(); ++i) {
      if (!filters[i].enabled) continue;
      out.labels[i] = std::move(part.labels[i]);
      out.cones[i] = part.cones[i];
      out.spacings[i] = part.spacings[i];
      out.depths[i] = part.depths[i];
    }
    out.width = std::max(out.width, part.width);
    out.height = std::max(out.height, part.height);
    out.seconds += part.seconds;
  }
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    if (!ridesOnSource(scene.swarms[i])) continue;
    size_t src = size_t(scene.swarms[i].copyOf);
    while (ridesOnSource(scene.swarms[src])) src = size_t(scene.swarms[src].copyOf);
    out.labels[i] = out.labels[src];
    out.cones[i] = out.cones[src];
    out.spacings[i] = out.spacings[src];
    out.depths[i] = out.depths[src];
  }
  return out;
}

namespace {

// What labels snap to (issue 33 §2): the flies each swarm shows in this
// view, seen by the visibility stage if it filters, else facing the eye.
LabelAnchors labelAnchors(Session& session, const Scene& scene, const View& view, const ViewVisibility& seen) {
  LabelAnchors out;
  out.warn = [&session](const std::string& line) { session.progress().warn(line); };
  if (scene.annotations.labels.empty()) return out;
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const auto& spec = scene.swarms[i];
    const Swarm& s = spec.swarm;
    const bool filtered = spec.filter.enabled && seen.labels.size() > i && seen.labels[i].size() == s.size();
    LabelAnchors::Swarm a{spec.style.name, {}};
    for (size_t k = 0; k < s.size(); ++k) {
      const Vec3d p(s.position[k]);
      const bool shown = filtered ? seen.labels[i][k] == 1
                                  : k < s.normal.size() && Vec3d(s.normal[k]).dot(view.camera.toEye(p)) > 0.0;
      if (shown) a.visible.push_back(p);
    }
    out.swarms.push_back(std::move(a));
  }
  return out;
}

}  // namespace

Drawing visualise(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view,
                  const ViewVisibility& seen) {
  std::vector<SwarmMarks> marks(scene.swarms.size());
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const auto& spec = scene.swarms[i];
    const Volume& volume = volumes.of(spec);
    const std::vector<uint8_t>* labels = spec.filter.enabled ? &seen.labels[i] : nullptr;
    View lit = view;
    if (spec.ownLight) lit.light = resolveLighting(spec.light, view.camera, volume);
    SwarmInView in{session, spec.swarm, spec.style, lit, volume, labels, seen.cones[i]};
    in.domain = spec.domain.get();
    if (seen.depths.size() > i) in.depths = seen.depths[i].get();
    if (spec.filter.enabled)
      for (size_t j = 0; j < scene.swarms.size(); ++j) {
        const auto& other = scene.swarms[j];
        if (j == i || !other.filter.enabled || other.filter.group != spec.filter.group || other.swarm.isoNormalised < 0)
          continue;
        in.occluders.push_back({&volumes.of(other), other.swarm.isoNormalised, other.domain.get()});
      }
    in.spacing = seen.spacings.size() > i && seen.spacings[i] > 0 ? seen.spacings[i] : particleSpacing(spec.swarm);
    marks[i].name = spec.style.name;
    marks[i].order = spec.style.drawOrder;
    marks[i].depthTest = spec.style.depthTest;
    // Points and marks, drawn then composed: about twice a stroke's size.
    session.limits().checkMemory(spec.site + " visualiser (" + spec.visualiserType + ")",
                double(spec.swarm.size()) * 2.0 * (48.0 + 16.0 * (spec.segmentsPerFly + 1)),
                "fewer 'segments' or flies");
    session.throwIfInterrupted("drawing");
    spec.visualiser->draw(in, marks[i].marks);
    const std::string few = fewMarksWarning(in, *spec.visualiser, spec.visualiserType, marks[i].marks);
    if (!few.empty()) session.progress().warn(few);
    drawClipCuts(session, scene, i, volumes, lit, marks[i].marks);
    // The print floor for lines: a thinner line is drawn at the floor (the
    // dots' floor keeps their tone in the stipple visualisers).
    for (Mark& m : marks[i].marks.marks)
      if (m.kind == Mark::Kind::Stroke && m.size < view.page.minLine) m.size = float(view.page.minLine);
  }
  Composition c;
  c.width = view.page.width;
  c.height = view.page.height;
  c.clip = view.page.printable();
  c.background = view.page.background;
  c.interleave = scene.output.interleave;
  c.pixel = 72.0 / view.page.dpi;
  Drawing d = compose(marks, c);
  if (scene.annotations.any()) annotate(d, scene.annotations, view, volumes.frame(), labelAnchors(session, scene, view, seen));
  if (scene.output.grey) toGrey(d);  // [output] grey: every format, the Python module's render too
  return d;
}

Drawing renderView(Session& session, const Scene& scene, const SceneVolumes& volumes, const View& view, int threads) {
  return visualise(session, scene, volumes, view, sceneVisibility(session, scene, volumes, view, threads));
}

std::string outputPath(const Scene& scene, const std::string& file, const RunOptions& opt) {
  if (!opt.outDir.empty()) return resolveRelative(opt.outDir, file);
  if (scene.dir.empty() && scene.file.front() == '<')
    badInput(scene.file + ": has no folder of its own: give --out DIR");
  return resolveRelative(scene.dir, file);
}

void checkOutputPaths(const Scene& scene, const RunOptions& opt) {
  std::vector<std::string> inputs;
  for (const auto& v : scene.volumes) {
    if (!v.file.empty()) inputs.push_back(v.file);
    if (!v.labelsFile.empty()) inputs.push_back(v.labelsFile);
  }
  if (scene.file.empty() || scene.file.front() != '<') inputs.push_back(scene.file);
  for (const auto& f : scene.output.files) refuseOverwritingInputs(outputPath(scene, f, opt), inputs);
}

void writeSceneParticles(const Scene& scene, const ParticleSource& particles, const std::string& path,
                         const RunOptions& opt) {
  std::vector<PlySwarm> swarms;
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const auto& spec = scene.swarms[i];
    const bool filtered = spec.filter.enabled && i < particles.seen.labels.size();
    swarms.push_back({&spec.swarm, spec.style.name, filtered ? &particles.seen.labels[i] : nullptr});
  }
  writeParticlesPly(path, swarms, particles.volume, particles.view,
                    {"scene " + scene.file, "seed " + std::to_string(opt.seed ? *opt.seed : scene.seed)});
}

std::vector<std::string> writeOutputs(Session& session, const Scene& scene, const Drawing& d, const RunOptions& opt,
                                      const ParticleSource* particles, std::vector<std::string>* notes) {
  std::vector<std::string> written;
  WriteOptions wo;
  wo.pngDpi = scene.output.dpi;
  wo.limits = session.limits();
  wo.plot.speedMmS = scene.output.plotterSpeedMmS;
  wo.plot.mergeMm = scene.output.plotMergeMm;
  PlotStats plot;
  wo.plotStats = &plot;
  for (const auto& f : scene.output.files) {
    session.throwIfInterrupted("writing");
    std::string path = outputPath(scene, f, opt);
    if (isParticleFormat(path)) {
      if (!particles) internalError("writeOutputs: " + path + " needs the volume and the view's visibility");
      writeSceneParticles(scene, *particles, path, opt);
    } else {
      plot = PlotStats{};
      writeDrawing(d, path, wo);
      if (notes && isPlotterFile(path)) notes->push_back(plotSummary(plot, wo.plot));
    }
    written.push_back(path);
  }
  return written;
}

}  // namespace vf
