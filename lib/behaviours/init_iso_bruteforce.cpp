// InitIsoBruteforce (thesis 4.1.2): samples the window on a regular lattice of
// step Δx with trilinear interpolation (the Catmull–Rom tricubic on a volume
// with interpolation = "cubic": Volume::surface*) and creates a fly wherever
// the iso-value lies between a sample and one of its three positive-axis
// neighbours, at the crossing of the field along the edge, with normal −g/|g|.
// Cost: one interpolation per lattice point plus a gradient per fly. Slabs of
// the lattice run in parallel; flies are merged in (z, y, x, axis) order so
// the output never depends on the thread count.
//
// A small Δx makes flies as 1/Δx² and lattice points as 1/Δx³, so prepare()
// estimates both before anything is allocated: crossings counted on a
// lattice no finer than four voxels scale by (coarse/Δx)² (a lattice edge
// crosses a surface of area A about A·(|nx|+|ny|+|nz|)/Δx² times), and a
// run past --max-particles or --max-memory is refused with the step that
// would fit. The lattice is then walked a slab of planes per step() call, so
// the runner shows progress and answers Ctrl-C while a long location runs.
//
// Jitter (issue 21 §6): flies on lattice edges sit in the lattice's rows and
// columns, and 25 floater steps leave that pattern plainly visible (`stats`
// lattice 2.0-2.6 on the scans and phantoms, 8.5 on the box's flat faces).
// By default each fly is moved once by a random offset in its tangent plane,
// uniform over a disc of radius `jitter`·Δx, and brought back onto a
// crossing of the surface (Newton steps, then a bracketed search along the
// gradient); some thirty samples per fly, a few percent of the typical
// script (docs/redistribution.md). `jitter = 0` is the thesis's exact
// lattice crossings (figure 4.3a).
//
// A swarm with a region or a clip (RunContext::within: the window box the
// runner keeps its flies in) walks only the lattice points whose edges can
// make a fly in that box, on the same global lattice: each fly's place,
// jitter and random value come from its own edge (streams keyed by the
// edge's global index), so the flies inside come out bit for bit as a walk
// of the whole window would make them, and time, memory and the limits
// follow the box (docs/scene-format.md, "Location follows the region").
// Within the box, blocks of lattice points and single crossings that the
// domain (RunContext::domain, FlyDomain::excludesBall) is sure to remove,
// jitter and all, are skipped before any sample or gradient is spent.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "core/limits.h"
#include "core/parallel.h"
#include "core/random.h"
#include "behaviours/behaviour.h"
#include "behaviours/iso_param.h"
#include "particles/surface_moves.h"
#include "volume/volume.h"

namespace vf {
namespace {

// Lattice samples per step() call: about a tenth of a second of work.
constexpr double kSamplesPerSlab = 8.0e6;

struct Lattice {
  size_t nx = 0, ny = 0, nz = 0;  // the whole window's: edge ids, and which edges exist
  Vec3d idx;                      // lattice step in index units per axis
  // The lattice points walked, [lo, hi) per axis; every edge starting at
  // one is tested. All of them unless the walk is limited to a box.
  std::array<size_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
  // Within the box, blocks of `block` points a side (from lo) that can make
  // no fly inside the domain are not walked; block 0: every point is.
  size_t block = 0;
  std::array<size_t, 3> blocks{0, 0, 0};
  std::vector<uint8_t> active;  // per block, x fastest
  double activePoints = 0;      // the points of the active blocks
  double points() const { return double(nx) * double(ny) * double(nz); }
  double boxPoints() const { return double(hi[0] - lo[0]) * double(hi[1] - lo[1]) * double(hi[2] - lo[2]); }
  double walked() const { return block ? activePoints : boxPoints(); }
  // Block (bi, bj, bk) is walked; false beyond the blocks (either side).
  bool activeBlock(size_t bi, size_t bj, size_t bk) const {
    if (!block) return true;
    if (bi >= blocks[0] || bj >= blocks[1] || bk >= blocks[2]) return false;
    return active[(bk * blocks[1] + bj) * blocks[0] + bi] != 0;
  }
  // Whether a block's samples are read: it is walked, or one of its -x,
  // -y, -z neighbours is and its edges end here. Indices past the blocks
  // (the samples one past the box) count as blocks whose neighbour may be.
  bool sampledBlock(size_t bi, size_t bj, size_t bk) const {
    if (!block) return true;
    return activeBlock(bi, bj, bk) || (bi && activeBlock(bi - 1, bj, bk)) || (bj && activeBlock(bi, bj - 1, bk)) ||
           (bk && activeBlock(bi, bj, bk - 1));
  }
};

// The lattice of `step` over the window; with `within`, only the points
// within `reach` of that box walked.
Lattice latticeFor(const Volume& vol, double step, const std::optional<WindowBox>& within = std::nullopt,
                   double reach = 0.0) {
  const Vec3d ext = vol.windowExtent();
  Lattice l;
  l.nx = size_t(std::floor(ext[0] / step + 1e-9)) + 1;
  l.ny = size_t(std::floor(ext[1] / step + 1e-9)) + 1;
  l.nz = size_t(std::floor(ext[2] / step + 1e-9)) + 1;
  l.idx = vol.windowToIndex(Vec3d(step));
  l.hi = {l.nx, l.ny, l.nz};
  if (!within) return l;
  if (within->empty()) {
    l.hi = l.lo;
    return l;
  }
  for (int a = 0; a < 3; ++a) {
    const size_t n = l.hi[size_t(a)];
    const double from = std::ceil((within->lo[a] - reach) / step), to = std::floor((within->hi[a] + reach) / step);
    l.lo[size_t(a)] = from <= 0.0 ? 0 : size_t(std::min(from, double(n)));
    l.hi[size_t(a)] = to < 0.0 ? 0 : size_t(std::min(to + 1.0, double(n)));
    l.hi[size_t(a)] = std::max(l.hi[size_t(a)], l.lo[size_t(a)]);
  }
  return l;
}

// Lattice points per block side: a block's test (FlyDomain::excludesBall
// on the ball round it) costs about what sampling a few of its points does.
constexpr size_t kBlock = 8;

// Marks the blocks of l's box that can make a fly inside `domain`. A fly
// from an edge starting in a block lies in the block's cube of side
// kBlock·step (its points and one step on) moved by at most `reach`, so a
// block whose ball round that cube the domain excludes makes none.
void markBlocks(Lattice& l, const FlyDomain& domain, double step, double reach, int threads) {
  l.block = kBlock;
  for (size_t a = 0; a < 3; ++a) l.blocks[a] = (l.hi[a] - l.lo[a] + kBlock - 1) / kBlock;
  l.active.assign(l.blocks[0] * l.blocks[1] * l.blocks[2], 0);
  const double side = double(kBlock) * step, radius = 0.5 * std::sqrt(3.0) * side + reach;
  std::vector<double> points(l.blocks[2], 0.0);
  parallelFor(l.blocks[2], threads, [&](size_t b, size_t e) {
    for (size_t bk = b; bk < e; ++bk)
      for (size_t bj = 0; bj < l.blocks[1]; ++bj)
        for (size_t bi = 0; bi < l.blocks[0]; ++bi) {
          const size_t c[3] = {bi, bj, bk};
          Vec3d centre;
          double count = 1.0;
          for (size_t a = 0; a < 3; ++a) {
            const size_t first = l.lo[a] + c[a] * kBlock;
            centre[int(a)] = (double(first) + 0.5 * double(kBlock)) * step;
            count *= double(std::min(first + kBlock, l.hi[a]) - first);
          }
          if (domain.excludesBall(centre, radius)) continue;
          l.active[(bk * l.blocks[1] + bj) * l.blocks[0] + bi] = 1;
          points[bk] += count;
        }
  });
  l.activePoints = 0;
  for (double p : points) l.activePoints += p;
}

// Calls emit(i, j, k, axis, a, b) for every lattice edge from a walked point
// of a plane in [kb, ke) whose ends a, b (value − iso) straddle the
// iso-value. Each sample depends on its own lattice point alone, so a walk
// of part of the lattice finds its edges exactly as the whole walk does.
template <typename Emit>
void walkPlanes(const Volume& vol, const Lattice& l, float iso, size_t kb, size_t ke, Emit&& emit) {
  if (kb >= ke) return;
  const size_t i0 = l.lo[0], j0 = l.lo[1], k0 = l.lo[2], wx = l.hi[0] - i0, wy = l.hi[1] - j0;
  // One sample past the walked points, where their edges end.
  const size_t sx = std::min(l.hi[0] + 1, l.nx) - i0, sy = std::min(l.hi[1] + 1, l.ny) - j0;
  const size_t bs = l.block ? l.block : std::max<size_t>(sx, 1);  // runs of points sharing a block
  std::vector<float> plane0(sx * sy), plane1(sx * sy);
  auto fill = [&](std::vector<float>& plane, size_t k) {
    const size_t bk = (k - k0) / bs;
    for (size_t j = 0; j < sy; ++j)
      for (size_t run = 0; run < sx; run += bs) {
        if (!l.sampledBlock(run / bs, j / bs, bk)) continue;
        for (size_t i = run; i < std::min(run + bs, sx); ++i)
          plane[j * sx + i] = float(vol.surfaceValueIndex(double(i0 + i) * l.idx[0], double(j0 + j) * l.idx[1],
                                                          double(k) * l.idx[2])) -
                              iso;
      }
  };
  auto edge = [&](size_t i, size_t j, size_t k, int axis, float a, float b) {
    // A crossing needs one sample at or above the iso-value and one below.
    if ((a >= 0.0f) != (b >= 0.0f)) emit(i, j, k, axis, a, b);
  };
  fill(plane0, kb);
  for (size_t k = kb; k < ke; ++k) {
    const bool hasNext = k + 1 < l.nz;
    if (hasNext) fill(plane1, k + 1);
    const size_t bk = (k - k0) / bs;
    for (size_t j = 0; j < wy; ++j)
      for (size_t run = 0; run < wx; run += bs) {
        if (!l.activeBlock(run / bs, j / bs, bk)) continue;
        for (size_t i = run; i < std::min(run + bs, wx); ++i) {
          const float v = plane0[j * sx + i];
          if (i0 + i + 1 < l.nx) edge(i0 + i, j0 + j, k, 0, v, plane0[j * sx + i + 1]);
          if (j0 + j + 1 < l.ny) edge(i0 + i, j0 + j, k, 1, v, plane0[(j + 1) * sx + i]);
          if (hasNext) edge(i0 + i, j0 + j, k, 2, v, plane1[j * sx + i]);
        }
      }
    std::swap(plane0, plane1);
  }
}

// Where the trilinear field crosses the iso-value on the lattice edge from
// `w` along `axis` (one step long; a ≥ 0 > b or the reverse at its ends), as
// a fraction of the edge. Linear interpolation of the two samples alone puts
// a fly on an edge that runs from a flat plateau (an MRI's background of
// exactly 0) into tissue inside the plateau, where ∇F = 0 and no
// reprojection can ever move it: the 11-16 voxel surface errors of issue 10.
// Bisection on the field itself, to 1/64 voxel, then linear interpolation
// in the last bracket, keeps every fly on the surface.
double crossingAlongEdge(const Volume& vol, const Lattice& l, size_t i, size_t j, size_t k, int axis, float iso,
                         float a, float b) {
  double p[3] = {double(i) * l.idx[0], double(j) * l.idx[1], double(k) * l.idx[2]};
  const double start = p[axis], length = l.idx[axis];
  auto f = [&](double t) {
    p[axis] = start + t * length;
    return vol.surfaceValueIndex(p[0], p[1], p[2]) - double(iso);
  };
  double lo = 0.0, hi = 1.0, fa = a, fb = b;
  const int iterations = int(std::clamp(std::ceil(std::log2(std::max(length * 64.0, 1.0))), 0.0, 30.0));
  for (int n = 0; n < iterations; ++n) {
    const double mid = 0.5 * (lo + hi), fm = f(mid);
    if ((fm >= 0.0) == (fa >= 0.0)) lo = mid, fa = fm;
    else hi = mid, fb = fm;
  }
  return lo + (hi - lo) * fa / (fa - fb);
}

// A jittered fly must find a crossing again within this reach (voxels) of
// where kJitterNewtonSteps full Newton steps leave it; one that does not (a
// plateau, a speck or sheet that only touches the iso-value) stays on its
// lattice edge.
constexpr double kJitterReachVoxels = 0.5;
constexpr int kJitterNewtonSteps = 3;

// The crossing nearest q along the gradient line through it, within
// `reach` either way, bracketed by samples and bisected as finely as the
// lattice crossings are (1/64 voxel, then linear): Newton steps alone can
// stop beside a local extremum that only touches the iso-value.
bool crossingNear(const Volume& vol, double iso, const Vec3d& dir, double reach, Vec3d& q) {
  auto f = [&](const Vec3d& x) { return vol.surfaceValue(x) - iso; };
  const double f0 = f(q);
  if (f0 == 0.0) return true;
  const double fractions[] = {1.0 / 64, 1.0 / 16, 1.0 / 8, 0.25, 0.5, 0.75, 1.0};
  double last = 0.0;
  for (double t : fractions) {
    for (double side : {1.0, -1.0}) {
      const double ft = f(q + dir * (side * t * reach));
      if ((ft >= 0.0) == (f0 >= 0.0)) continue;
      double lo = side * last * reach, hi = side * t * reach, flo = f(q + dir * lo), fhi = ft;
      for (int k = 0; k < 10 && std::abs(hi - lo) > reach / 64.0; ++k) {
        const double mid = 0.5 * (lo + hi), fm = f(q + dir * mid);
        if ((fm >= 0.0) == (flo >= 0.0)) lo = mid, flo = fm;
        else hi = mid, fhi = fm;
      }
      q += dir * (lo + (hi - lo) * flo / (flo - fhi));
      return true;
    }
    last = t;
  }
  return false;
}

// Where the scan's cut faces meet the window, the clamped field mirrors
// itself and Newton steps slide along the face: such flies keep their edge.
bool onWindowFace(const Vec3d& q, const Vec3d& extent) {
  for (int a = 0; a < 3; ++a)
    if (q[a] <= 0.0 || q[a] >= extent[a]) return true;
  return false;
}

// Moves the fly at w (normal n) by the offset the two uniform numbers u1, u2
// pick on the disc of `radius` in its tangent plane, then back onto the
// surface; where the surface cannot be found again from there (noise, thin
// parts), from half and then a quarter of the offset. False (w, n untouched)
// when none comes back.
bool jitterOnSurface(const Volume& vol, double iso, double radius, double u1, double u2, Vec3d& w, Vec3d& n) {
  Vec3d t1, t2;
  randomWalkTangents(n, t1, t2);
  const double angle = 2.0 * M_PI * u1;
  const Vec3d offset = (t1 * std::cos(angle) + t2 * std::sin(angle)) * (radius * std::sqrt(u2));
  const double reach = kJitterReachVoxels * vol.meanVoxelInWindow();
  for (double scale : {1.0, 0.5, 0.25}) {
    Vec3d q = clampToWindow(w + offset * scale, vol.windowExtent());
    Vec3d g = reproject(vol, q, iso, 1.0, kJitterNewtonSteps, radius);
    const double gl = g.length();
    if (!(gl > 0.0) || !crossingNear(vol, iso, g / gl, reach, q)) continue;
    if ((q - w).length() > 2.0 * radius || onWindowFace(q, vol.windowExtent())) continue;
    g = vol.surfaceGradient(q);
    if (!(g.length() > 0.0)) continue;
    w = q;
    n = -g / g.length();
    return true;
  }
  return false;
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

class InitIsoBruteforce : public Behaviour {
 public:
  InitIsoBruteforce(Params& p, const BuildContext& c) {
    isoParam_ = IsoParam::read(p, "iso", "required: raw number, \"N%\" of the format range, \"N normalised\", or named "
                               "from the scan's histogram: \"otsu\", \"otsu:K\", \"suggested:N\" (as `info` prints them)");
    step_ = p.getDouble("step", 0.01, "lattice step Δx as a fraction of the window; flies and memory are estimated "
                        "first and a step past --max-particles / --max-memory is refused");
    append_ = p.getBool("append", false, "keep existing flies instead of replacing them");
    stepMm_ = p.getDouble("step_mm", 0.0, "Δx on the page instead, in mm at the scene's view and page (0 = off; not "
                          "with 'step'): the stipple tone then stays when the camera zooms");
    jitter_ = p.getDouble("jitter", kDefaultJitter, "each fly moved once by a random offset in its tangent plane, within "
                          "this many Δx, and back onto the surface: no lattice rows left after redistribution (0 = the "
                          "exact lattice crossings of thesis figure 4.3a)");
    if (c.documenting) return;
    if (!isoParam_.given) p.fail("iso", "missing required key 'iso'");
    checkPageLength(p, "step", stepMm_);
    if (!(step_ > 0.0)) p.fail("step", "'step' must be positive, got " + formatNumber(step_));
    if (!(jitter_ >= 0.0 && jitter_ <= 4.0)) p.fail("jitter", "'jitter' must be 0..4 (times Δx), got " + formatNumber(jitter_));
    stepSite_ = p.site(stepMm_ > 0 ? "step_mm" : "step");
  }

  void prepare(const Volume& v, const ResourceLimits& limits) override { prepareIn(v, limits, std::nullopt); }
  void prepareWithin(const Volume& v, const ResourceLimits& limits, const WindowBox& within) override {
    prepareIn(v, limits, within);
  }

  void init(Swarm& swarm, RunContext& ctx) override {
    within_ = ctx.within;
    if (stepMm_ > 0.0) {
      step_ = ctx.windowFromPageMm(stepMm_, stepSite_ + ": 'step_mm'");
      checkLimits(ctx.volume, ctx.session.limits());
    }
    lattice_ = latticeFor(ctx.volume, step_, within_, reach());
    if (ctx.domain) markBlocks(lattice_, *ctx.domain, step_, skipReach(), ctx.threads);
    nextPlane_ = lattice_.lo[2];
    done_ = false;
    created_ = 0;
    stayed_ = 0;
    skipped_ = 0;
    if (!append_) swarm.clear();
    // The estimate passed the limits in prepare(); growth past it is geometric.
    swarm.reserve(swarm.size() + size_t(estimated_ * 1.05));
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    const Volume& vol = ctx.volume;
    const Lattice& l = lattice_;
    const double perPlane = std::max(1.0, double(l.hi[0] - l.lo[0]) * double(l.hi[1] - l.lo[1]));
    const size_t slab = std::max<size_t>(1, size_t(kSamplesPerSlab / perPlane));
    const size_t kb = nextPlane_, ke = std::min(l.hi[2], kb + slab);
    const float iso = float(iso_);
    const uint64_t stream = streamId("InitIsoBruteforce", ctx.swarmIndex);
    const uint64_t jitterStream = streamId("InitIsoBruteforce jitter", ctx.swarmIndex);
    const double radius = jitter_ * step_;
    // A fly the domain is sure to remove is not worth its gradient and jitter.
    const double reachOut = skipReach();
    const FlyDomain* domain = ctx.domain;

    struct Found { Vec3f p, n; float r; bool stayed; };
    const size_t planes = ke - kb;
    const size_t chunks = std::min(planes, size_t(ctx.threads) * 4);
    std::vector<std::vector<Found>> parts(std::max<size_t>(chunks, 1));
    std::vector<size_t> skipped(parts.size(), 0);
    parallelChunks(planes, ctx.threads, chunks, [&](size_t c, size_t b, size_t e) {
      auto& out = parts[c];
      walkPlanes(vol, l, iso, kb + b, kb + e, [&](size_t i, size_t j, size_t k, int axis, float a, float bv) {
        Vec3d w(double(i) * step_, double(j) * step_, double(k) * step_);
        w[axis] += crossingAlongEdge(vol, l, i, j, k, axis, iso, a, bv) * step_;
        if (domain && domain->excludesBall(w, reachOut)) {
          ++skipped[c];
          return;
        }
        Vec3d g = vol.surfaceGradient(w);
        double len = g.length();
        Vec3d n = len > 0.0 ? -g / len : Vec3d(0.0);
        if (len == 0.0) n[axis] = a < bv ? -1.0 : 1.0;
        const uint64_t edge = ((uint64_t(k) * l.ny + j) * l.nx + i) * 3 + uint64_t(axis);
        const bool stayed = radius > 0.0 && !jitterOnSurface(vol, iso, radius, uniform01(ctx.seed, jitterStream, 2 * edge),
                                                               uniform01(ctx.seed, jitterStream, 2 * edge + 1), w, n);
        out.push_back({Vec3f(w), Vec3f(n), float(uniform01(ctx.seed, stream, edge)), stayed});
      });
    });
    size_t found = 0;
    for (const auto& p : parts) found += p.size();
    // The estimate is a scaling law; a real count far past it still stops
    // here, before the swarm grows by it.
    ctx.session.limits().checkParticles(stepSite_ + ": " + stepText(), double(created_ + found), "");
    for (const auto& part : parts)
      for (const auto& f : part) {
        swarm.add(f.p, f.n, f.r);
        stayed_ += f.stayed;
      }
    created_ += found;
    for (size_t n : skipped) skipped_ += n;
    nextPlane_ = ke;
    if (nextPlane_ >= l.hi[2]) {
      swarm.locationStep = step_;
      swarm.isoNormalised = iso_;
      swarm.isoName = isoName_;
      done_ = true;
    }
  }

  bool done() const override { return done_; }
  double fractionDone() const override {
    const size_t planes = lattice_.hi[2] - lattice_.lo[2];
    return planes ? double(nextPlane_ - lattice_.lo[2]) / double(planes) : 0.0;
  }
  std::string report() const override {
    std::string r = std::to_string(created_) + " flies at iso " + isoName_;
    if (jitter_ > 0.0) r += ", jittered (" + std::to_string(stayed_) + " kept on their lattice edge)";
    if (within_ || lattice_.block) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "; walked %.0f of %.0f lattice points (%.1f%%: where the region can hold flies)",
                    lattice_.walked(), lattice_.points(), 100.0 * lattice_.walked() / std::max(1.0, lattice_.points()));
      r += buf;
    }
    if (skipped_) r += "; " + std::to_string(skipped_) + " crossings too far outside the region to keep";
    return r;
  }

 private:
  // "'step' 0.01", or "'step_mm' 0.5 (0.004 window units)".
  std::string stepText() const {
    if (stepMm_ == 0.0) return "'step' " + shortNumber(step_);
    return "'step_mm' " + shortNumber(stepMm_) + " (" + shortNumber(step_) + " window units)";
  }

  void prepareIn(const Volume& v, const ResourceLimits& limits, const std::optional<WindowBox>& within) {
    iso_ = isoParam_.resolve(v);
    isoName_ = isoParam_.describe(v);
    within_ = within;
    // A page step is known only with the view (init); its limits are
    // checked there, still before the lattice is walked.
    if (stepMm_ == 0.0) checkLimits(v, limits);
  }

  // How far (window units) outside within_ a walked lattice point may lie
  // and still make a fly inside: a fly sits on an edge one step long from
  // its point, and an accepted jitter moves it at most 2·jitter·Δx from
  // there (jitterOnSurface); one step more absorbs rounding in the box, the
  // float positions and the domain's tests.
  double reach() const { return (2.0 * jitter_ + 2.0) * step_; }
  // How far a fly may end from its crossing on the edge: an accepted jitter
  // moves it at most 2·jitter·Δx; the micro-unit covers its float position.
  double skipReach() const { return 2.0 * jitter_ * step_ + 1e-6; }

  // Refuses a step whose flies or lattice would not fit, naming the step
  // (in the form the scene gave it) that would. With a region only its
  // box's lattice points and flies count: they are all that is walked.
  void checkLimits(const Volume& v, const ResourceLimits& lim) {
    const std::string what = stepSite_ + ": " + stepText();
    const double toGiven = stepMm_ > 0.0 ? stepMm_ / step_ : 1.0;
    auto fitText = [&](double fitStep) {
      return fitStep > 0 ? (stepMm_ > 0.0 ? "step_mm " : "step ") + shortNumber(fitStep * toGiven) + " or larger would fit"
                         : std::string();
    };
    // Edge ids (the random streams' keys) number the whole window's
    // lattice, whatever part of it is walked.
    const Vec3d n = v.windowExtent() / step_ + Vec3d(1.0);
    const double edges = 3.0 * n[0] * n[1] * n[2];
    constexpr double kMaxEdges = 1.8e19;  // below 2^64
    if (!(edges < kMaxEdges))
      badInput(what + " would number " + shortNumber(edges) + " lattice edges (more than 64 bits hold); " +
               fitText(step_ * std::cbrt(edges / kMaxEdges) * 1.01));
    const double points = latticeFor(v, step_, within_, reach()).boxPoints();
    constexpr double kMaxPoints = 4.0e9;
    const double fitting = std::min(double(lim.maxParticles), double(lim.maxMemory) / kBytesPerFly);
    // Each lattice point starts at most three edges, so when that bound
    // fits no estimate is needed.
    estimated_ = 3.0 * points <= fitting ? 0.0 : estimateFlies(v);
    // Flies scale as 1/step², lattice points as 1/step³: the step that
    // fits is the larger of the two.
    double fitStep = 0;
    if (estimated_ > fitting) fitStep = step_ * std::sqrt(estimated_ / fitting) * 1.05;
    if (points > kMaxPoints) fitStep = std::max(fitStep, step_ * std::cbrt(points / kMaxPoints) * 1.01);
    const std::string fit = fitText(fitStep);
    lim.checkParticles(what, estimated_, fit);
    lim.checkMemory(what + " (about " + shortNumber(estimated_) + " flies at ~1 KiB each)", estimated_ * kBytesPerFly, fit);
    if (points > kMaxPoints)
      badInput(what + " would sample " + shortNumber(points) + " lattice points (at most 4e9); " + fit);
  }

  // Crossings on a lattice no finer than four voxels, scaled to step_: a
  // guard, not a count (the slabs check the real count as they go).
  double estimateFlies(const Volume& v) const {
    const Vec3d vox = v.voxelInWindow();
    const double coarse = std::max(step_, 4.0 * std::max({vox[0], vox[1], vox[2]}));
    const Lattice l = latticeFor(v, coarse, within_, reach());
    const int threads = resolveThreads(0);
    const size_t planes = l.hi[2] - l.lo[2];
    const size_t chunks = std::min(planes, size_t(threads) * 4);
    std::vector<double> counts(std::max<size_t>(chunks, 1), 0.0);
    parallelChunks(planes, threads, chunks, [&](size_t c, size_t b, size_t e) {
      walkPlanes(v, l, float(iso_), l.lo[2] + b, l.lo[2] + e,
                 [&](size_t, size_t, size_t, int, float, float) { counts[c] += 1.0; });
    });
    double total = 0;
    for (double c : counts) total += c;
    return total * (coarse / step_) * (coarse / step_);
  }

  IsoParam isoParam_;
  std::string isoName_;
  std::string stepSite_;
  static constexpr double kDefaultJitter = 1.0;
  double iso_ = 0.5, step_ = 0.01, stepMm_ = 0.0, estimated_ = 0, jitter_ = kDefaultJitter;
  bool append_ = false, done_ = false;
  size_t created_ = 0, nextPlane_ = 0, stayed_ = 0, skipped_ = 0;
  Lattice lattice_;
  std::optional<WindowBox> within_;  // RunContext::within (prepareWithin's box before init)
};

}  // namespace

VF_REGISTER_BEHAVIOUR(InitIsoBruteforce, "InitIsoBruteforce",
                      "flies at every crossing of the iso-surface with a regular lattice of step Δx (4.1.2)");

}  // namespace vf
