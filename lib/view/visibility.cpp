#include "view/visibility.h"

#include "volume/volume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/session.h"
#include "core/parallel.h"
#include "particles/cell_grid.h"
#include "particles/swarm_stats.h"
#include "view/cell_ranges.h"
#include "view/trilinear_ray.h"
#include "view/view_invariants.h"

namespace vf {

ConeShape coneFor(const FilterSettings& f, double spacing) {
  ConeShape c;
  c.radius = (f.radius > 0 ? f.radius : kDefaultConeRadius) * spacing;
  c.length = (f.length > 0 ? f.length : kDefaultConeLength) * spacing;
  c.slack = (f.slack >= 0 ? f.slack : kDefaultDepthSlack) * spacing;
  c.triangles = f.triangles;
  return c;
}

double nearFieldLength(const FilterSettings& f, double spacing, double voxel) {
  const double voxels = f.nearField >= 0 ? f.nearField : kDefaultNearFieldVoxels;
  if (!(voxels > 0)) return 0.0;
  const double slack = f.slack >= 0 ? f.slack : kDefaultDepthSlack;
  const double length = f.length > 0 ? f.length : kDefaultConeLength;
  return std::max(voxels * voxel, (slack + length) * spacing);
}

std::array<int, 2> bufferSize(const BufferSettings& b, const View& view, double spacing) {
  // The buffer covers the camera's page: the printable box inside the margins.
  const PageBox page = view.page.printable();
  const double longer = std::max(page.width, page.height);
  double across = b.resolution > 0 ? double(b.resolution) : view.page.pixelsAcross() * b.oversample;
  if (b.resolution == 0 && spacing > 0) {
    // Page points per window unit at the target's depth, so pixels per
    // spacing = across / longer · scale · spacing.
    const double need = kMinPixelsPerSpacing * longer / (view.camera.scale() * spacing);
    across = std::max(across, std::min(need, double(kMaxAutoBuffer)));
  }
  return {std::max(1, int(std::lround(across * page.width / longer))),
          std::max(1, int(std::lround(across * page.height / longer)))};
}

std::vector<Vec3f> facingNormals(const Swarm& swarm, const Volume& volume, int threads) {
  std::vector<Vec3f> out(swarm.size());
  parallelFor(swarm.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      Vec3d g = volume.gradient(Vec3d(swarm.position[i]), kFacingHalfStep);
      const double len = g.length();
      // A flat spot (or a fly off the data) keeps its stored normal.
      if (!(len > 0) || !std::isfinite(len)) {
        out[i] = swarm.normal[i];
        continue;
      }
      // Flies' normals are −g/|g| (behaviours/init_iso_bruteforce.cpp).
      g /= -len;
      out[i] = Vec3f(float(g.x()), float(g.y()), float(g.z()));
    }
  });
  return out;
}

namespace {

// ID-buffer memory kept in the session between views, one scratch per view
// splatting at once (turntable frames run side by side).
struct SplatScratchPool {
  std::mutex mutex;
  std::vector<std::unique_ptr<SplatScratch>> free;
};

class PooledScratch {
 public:
  explicit PooledScratch(Session* session) : pool_(session ? &session->resource<SplatScratchPool>() : nullptr) {
    if (!pool_) return;
    std::lock_guard<std::mutex> lock(pool_->mutex);
    if (!pool_->free.empty()) {
      scratch_ = std::move(pool_->free.back());
      pool_->free.pop_back();
    }
  }
  ~PooledScratch() {
    if (!pool_ || !scratch_) return;
    std::lock_guard<std::mutex> lock(pool_->mutex);
    pool_->free.push_back(std::move(scratch_));
  }
  PooledScratch(const PooledScratch&) = delete;
  PooledScratch& operator=(const PooledScratch&) = delete;
  SplatScratch* get() {
    if (!pool_) return nullptr;
    if (!scratch_) scratch_ = std::make_unique<SplatScratch>();
    return scratch_.get();
  }

 private:
  SplatScratchPool* pool_;
  std::unique_ptr<SplatScratch> scratch_;
};

// Runs the near-field check on every filtering swarm that asks for it;
// returns its seconds. A swarm's flies are walked through the iso-surfaces
// of every filtering swarm of its group, its own included, so a surface
// hides them whether or not its flies could.
double nearFieldCheck(const std::vector<const Swarm*>& swarms, const std::vector<FilterSettings>& filters,
                      const std::vector<size_t>& filtering, const std::vector<uint64_t>& digests,
                      const SwarmSurfaces& surfaces, const View& view, int layers, int threads, ViewVisibility& out) {
  const auto start = std::chrono::steady_clock::now();
  for (size_t i : filtering) {
    const Volume* own = surfaces.of(i);
    const double length = nearFieldLength(filters[i], out.spacings[i], own->meanVoxelInWindow());
    if (!(length > 0)) continue;
    // The group's surfaces, by the volume and domain they live in: a surface
    // hides only inside its own swarm's domain.
    struct Surfaces { const Volume* volume; const FlyDomain* domain; std::vector<double> iso; };
    std::vector<Surfaces> walks;
    for (size_t j : filtering) {
      const double v = swarms[j]->isoNormalised;
      if (filters[j].group != filters[i].group || v < 0) continue;
      auto w = std::find_if(walks.begin(), walks.end(), [&](const Surfaces& x) {
        return x.volume == surfaces.of(j) && x.domain == surfaces.domain(j);
      });
      if (w == walks.end()) w = walks.insert(walks.end(), Surfaces{surfaces.of(j), surfaces.domain(j), {}});
      if (std::find(w->iso.begin(), w->iso.end(), v) == w->iso.end()) w->iso.push_back(v);
    }
    std::vector<uint8_t>& labels = out.labels[i];
    std::vector<uint8_t> seen(labels.size());
    for (size_t k = 0; k < labels.size(); ++k) seen[k] = labels[k] == 1;
    for (const Surfaces& w : walks) {
      const double voxel = w.volume->meanVoxelInWindow();
      // Block ranges pay only on long walks; kept in the session across views.
      std::shared_ptr<const CellRanges> ranges;
      if (length > 4.0 * CellRanges::kBlock * voxel)
        ranges = surfaces.session ? cellRanges(*surfaces.session, *w.volume, threads)
                                  : std::make_shared<const CellRanges>(*w.volume, threads);
      const auto anchors = cachedSurfaceAnchors(surfaces.session, *swarms[i], digests[i], *w.volume, w.iso, seen, threads);
      const std::vector<uint8_t> hidden =
          nearFieldHidden(*w.volume, w.iso, swarms[i]->position, seen, view.camera, length,
                          kOwnMaterialToleranceVoxels * voxel, threads, w.domain, ranges.get(), anchors.get());
      for (size_t k = 0; k < labels.size(); ++k)
        if (hidden[k]) {
          labels[k] = layers >= 2 ? 2 : kOccludedDeeper;
          seen[k] = 0;
        }
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool conesDecide(const std::vector<const Swarm*>& swarms, const std::vector<FilterSettings>& filters,
                 const SwarmSurfaces& surfaces) {
  for (size_t i = 0; i < swarms.size(); ++i) {
    const FilterSettings& f = filters[i];
    if (!f.enabled) continue;
    if (f.cones == FilterSettings::Cones::Always || f.layers > 1 || f.keepDepths) return true;
    if (!surfaces.of(i) || swarms[i]->isoNormalised < 0) return true;
    // Only the whole line of sight leaves the cones nothing to settle.
    if (!std::isinf(f.nearField >= 0 ? f.nearField : kDefaultNearFieldVoxels)) return true;
  }
  return false;
}

ViewVisibility computeVisibility(const std::vector<const Swarm*>& swarms, const std::vector<FilterSettings>& filters,
                                 const View& view, const BufferSettings& buffer, int threads,
                                 const SwarmSurfaces& surfaces) {
  const auto start = std::chrono::steady_clock::now();
  ViewVisibility out;
  out.labels.resize(swarms.size());
  out.cones.resize(swarms.size());
  out.spacings.assign(swarms.size(), 0.0);
  out.depths.resize(swarms.size());
  std::vector<SplatSet> sets;
  std::vector<size_t> setOf;
  std::vector<std::shared_ptr<const SwarmInvariants>> kept(swarms.size());
  std::vector<uint64_t> digests(swarms.size(), 0);
  int layers = 1;
  double densest = 0.0;
  for (size_t i = 0; i < swarms.size(); ++i) {
    if (!filters[i].enabled) continue;
    const Volume* volume = surfaces.of(i);
    digests[i] = surfaces.session ? fliesDigest(*swarms[i], threads) : 0;
    kept[i] = swarmInvariants(surfaces.session, *swarms[i], digests[i], volume, threads);
    double spacing = kept[i]->spacing;
    out.spacings[i] = spacing;
    // A lone fly has no spacing; any small cone still tells whether it faces the eye.
    if (spacing <= 0.0) spacing = 1e-3;
    densest = densest > 0 ? std::min(densest, spacing) : spacing;
    out.cones[i] = coneFor(filters[i], spacing);
    sets.push_back({&swarms[i]->position, volume ? &kept[i]->facing : &swarms[i]->normal, out.cones[i]});
    setOf.push_back(i);
    layers = std::max(layers, filters[i].layers);
  }
  const auto prepared = std::chrono::steady_clock::now();
  out.prepareSeconds = std::chrono::duration<double>(prepared - start).count();
  const auto size = bufferSize(buffer, view, densest);
  out.width = size[0];
  out.height = size[1];
  if (!sets.empty()) {
    SplatOptions opt;
    opt.width = size[0];
    opt.height = size[1];
    opt.layers = layers;
    opt.threads = threads;
    PooledScratch scratch(surfaces.session);
    opt.scratch = scratch.get();
    std::shared_ptr<IdBuffer> depths;
    for (size_t i : setOf)
      if (filters[i].keepDepths && !depths) depths = std::make_shared<IdBuffer>();
    opt.firstPass = depths.get();
    auto labels = conesDecide(swarms, filters, surfaces) ? splatVisibility(sets, view.camera, opt)
                                                         : facingFlies(sets, view.camera, opt);
    for (size_t i : setOf)
      if (filters[i].keepDepths) out.depths[i] = depths;
    for (size_t s = 0; s < sets.size(); ++s) out.labels[setOf[s]] = std::move(labels[s]);
    out.splatSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - prepared).count();
    bool walkable = true;
    for (size_t i : setOf) walkable = walkable && surfaces.of(i);
    if (walkable) out.nearSeconds = nearFieldCheck(swarms, filters, setOf, digests, surfaces, view, layers, threads, out);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace vf
