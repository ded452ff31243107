#include "scene/runner.h"

#include <algorithm>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/limits.h"
#include "core/session.h"
#include "core/parallel.h"
#include "output/compose.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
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

}  // namespace

Volume loadSceneVolume(Session& session, const Scene& scene) {
  Progress& progress = session.progress();
  progress.begin("load volume");
  VoxelData data;
  if (!scene.volume.phantom.empty()) {
    PhantomShape shape;
    try {
      shape = parsePhantomShape(scene.volume.phantom);
      data = makePhantom(shape, scene.volume.phantomSize, 1);
    } catch (const Error& e) {
      badInput(scene.volume.location + ": [volume]: " + e.what());
    }
  } else {
    try {
      data = loadVoxelData(scene.volume.file, scene.volume.loadOptions(session.limits()));
    } catch (const Error& e) {
      // Say which scene line asked for the file, then what is wrong with it.
      if (e.kind() != ErrorKind::BadInput) throw;
      badInput(scene.volume.location + ": [volume]: " + e.what());
    }
  }
  Volume v(std::move(data));
  progress.end(v.source() + " " + std::to_string(v.dims()[0]) + "x" + std::to_string(v.dims()[1]) + "x" +
               std::to_string(v.dims()[2]));
  return v;
}

void runScripts(Session& session, Scene& scene, const Volume& volume, const RunOptions& opt) {
  Progress& progress = session.progress();
  const ResourceLimits& limits = session.limits();
  progress.begin("prepare scene");
  prepareScene(scene, volume, limits);
  progress.end(std::to_string(scene.swarms.size()) + " swarm(s)");
  RunContext ctx{session, volume};
  ctx.seed = opt.seed ? *opt.seed : scene.seed;
  ctx.threads = resolveThreads(opt.threads);
  ctx.backend = opt.backend;
  ctx.device = opt.device;
  // Page lengths (step_mm, spacing_mm, sigma_mm) are measured in the first
  // view: mm = window units · scale (pt per unit) · 25.4/72.
  ctx.pageMmPerUnit = sceneViews(scene, volume).front().camera.scale() * 25.4 / 72.0;
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    auto& spec = scene.swarms[i];
    ctx.swarmIndex = i;
    if (spec.copyOf >= 0) {
      // Scripts run in scene order, so the source's flies are final here.
      limits.checkMemory(spec.site + ": copy_of", double(scene.swarms[size_t(spec.copyOf)].swarm.size()) * kBytesPerFly, "");
      spec.swarm = scene.swarms[size_t(spec.copyOf)].swarm;
      spec.swarm.name = spec.style.name;
      progress.begin(spec.style.name + ": copy of " + scene.swarms[size_t(spec.copyOf)].style.name);
      progress.end(std::to_string(spec.swarm.size()) + " flies");
    }
    for (size_t k = 0; k < spec.script.size(); ++k) {
      auto& step = spec.script[k];
      progress.begin(spec.style.name + ": " + step.type);
      session.throwIfInterrupted("the scripts");
      step.behaviour->init(spec.swarm, ctx);
      while (!step.behaviour->done()) {
        step.behaviour->step(spec.swarm, ctx);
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

std::vector<View> sceneViews(const Scene& scene, const Volume& volume) {
  return {makeView("main", scene.camera, scene.output.page(), volume, scene.light)};
}

ViewVisibility sceneVisibility(Session& session, const Scene& scene, const Volume& volume, const View& view,
                               int threads) {
  std::vector<const Swarm*> swarms;
  std::vector<std::string> groups;
  for (const auto& spec : scene.swarms) {
    swarms.push_back(&spec.swarm);
    if (spec.filter.enabled && std::find(groups.begin(), groups.end(), spec.filter.group) == groups.end())
      groups.push_back(spec.filter.group);
  }
  // One ID buffer per filter group; swarms outside the group take no part.
  ViewVisibility out;
  out.labels.resize(swarms.size());
  out.cones.resize(swarms.size());
  out.spacings.assign(swarms.size(), 0.0);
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
    const double bytes = across * across * 16.0;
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
    }
    ViewVisibility part = computeVisibility(swarms, filters, view, scene.visibility, resolveThreads(threads), &volume);
    for (size_t i = 0; i < swarms.size(); ++i) {
      if (!filters[i].enabled) continue;
      out.labels[i] = std::move(part.labels[i]);
      out.cones[i] = part.cones[i];
      out.spacings[i] = part.spacings[i];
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
  }
  return out;
}

Drawing visualise(Session& session, const Scene& scene, const Volume& volume, const View& view,
                  const ViewVisibility& seen) {
  std::vector<SwarmMarks> marks(scene.swarms.size());
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const auto& spec = scene.swarms[i];
    const std::vector<uint8_t>* labels = spec.filter.enabled ? &seen.labels[i] : nullptr;
    SwarmInView in{session, spec.swarm, spec.style, view, volume, labels, seen.cones[i]};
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
  }
  Composition c;
  c.width = view.page.width;
  c.height = view.page.height;
  c.clip = view.page.printable();
  c.background = view.page.background;
  c.interleave = scene.output.interleave;
  c.pixel = 72.0 / view.page.dpi;
  return compose(marks, c);
}

Drawing renderView(Session& session, const Scene& scene, const Volume& volume, const View& view, int threads) {
  return visualise(session, scene, volume, view, sceneVisibility(session, scene, volume, view, threads));
}

std::string outputPath(const Scene& scene, const std::string& file, const RunOptions& opt) {
  if (!opt.outDir.empty()) return resolveRelative(opt.outDir, file);
  if (scene.dir.empty() && scene.file.front() == '<')
    badInput(scene.file + ": has no folder of its own: give --out DIR");
  return resolveRelative(scene.dir, file);
}

void checkOutputPaths(const Scene& scene, const RunOptions& opt) {
  std::vector<std::string> inputs{scene.volume.file};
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
                                      const ParticleSource* particles) {
  std::vector<std::string> written;
  WriteOptions wo;
  wo.pngDpi = scene.output.dpi;
  wo.limits = session.limits();
  for (const auto& f : scene.output.files) {
    session.throwIfInterrupted("writing");
    std::string path = outputPath(scene, f, opt);
    if (isParticleFormat(path)) {
      if (!particles) internalError("writeOutputs: " + path + " needs the volume and the view's visibility");
      writeSceneParticles(scene, *particles, path, opt);
    } else {
      writeDrawing(d, path, wo);
    }
    written.push_back(path);
  }
  return written;
}

}  // namespace vf
