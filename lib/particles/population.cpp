#include "particles/population.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/parallel.h"
#include "core/random.h"
#include "particles/surface_moves.h"

namespace vf {

namespace {

// Flies closer than this are one point: no direction, full weight.
constexpr double kTiny = 1e-6;

// The split test looks this far (in h) for a sparser fly, so about one fly
// in seven splits per round in a uniformly sparse patch instead of all of
// them at once, which would overshoot into a crowd.
constexpr double kSplitReach = 1.5;

constexpr int kSplitTries = 6;

bool before(float da, uint64_t ka, float db, uint64_t kb) { return da < db || (da == db && ka < kb); }

}  // namespace

void surveyReference(const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<Vec3f>& normal, PopulationSurvey& out, int threads,
                     const std::vector<float>* flySpacing) {
  const size_t n = pos.size();
  out.density.assign(n, 0.0f);
  out.push.assign(n, Vec3f(0.0f));
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const double h = flySpacing ? double((*flySpacing)[i]) : s.spacing, reach2 = 4.0 * h * h, tiny = kTiny * h;
      const Vec3d p(pos[i]);
      double rho = 0.0;
      Vec3d push(0.0);
      grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& qf) {
        if (j == i) return;
        const Vec3d r = p - Vec3d(qf);
        const double d2 = r.lengthSqr();
        if (d2 >= reach2) return;
        const double x2 = d2 / (h * h), w = (1.0 - 0.25 * x2) * (1.0 - 0.25 * x2);
        rho += w;
        if (d2 > tiny * tiny) push += r * (w / std::sqrt(d2));
      });
      out.density[i] = float(rho);
      out.push[i] = Vec3f(tangentPart(push, Vec3d(normal[i])));
    }
  });
}

uint64_t populationKey(const PopulationSettings& s, uint64_t round, uint32_t i) {
  return randomBits(s.seed, s.stream, (round << 32) | i);
}

void decideReference(const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<float>& density, uint64_t round, std::vector<uint8_t>& decision, int threads,
                     const std::vector<float>* flySpacing) {
  const size_t n = pos.size();
  decision.assign(n, kKeep);
  const float removeAt = float(s.removeAbove * kHexDensity), addAt = float(s.addBelow * kHexDensity);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const float h = flySpacing ? (*flySpacing)[i] : float(s.spacing);
      const float close2 = 0.25f * h * h, removeReach2 = h * h, splitReach2 = float(kSplitReach * kSplitReach) * h * h;
      const float di = density[i];
      const uint64_t ki = populationKey(s, round, uint32_t(i));
      bool hasClose = false, mostCrowded = true, mostCrowdedClose = true, sparsest = true;
      grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& q) {
        const float d2 = (pos[i] - q).lengthSqr();
        if (j == i || d2 >= splitReach2) return;
        const uint64_t kj = populationKey(s, round, j);
        const bool first = before(density[j], kj, di, ki);
        if (d2 < close2) { hasClose = true; mostCrowdedClose = mostCrowdedClose && first; }
        if (d2 < removeReach2) mostCrowded = mostCrowded && first;
        sparsest = sparsest && !first;
      });
      // Two flies closer than h/2 are a clump even where the density is
      // fine (across a sheet thinner than h, on a speck smaller than h): of
      // every clump the more crowded fly goes.
      if ((hasClose && mostCrowdedClose) || (di > removeAt && mostCrowded)) decision[i] = kRemove;
      else if (di < addAt && !hasClose && sparsest) decision[i] = kSplit;
    }
  });
}

namespace {

double spacingOf(const PopulationSettings& s, const std::vector<float>* flySpacing, uint32_t i) {
  return flySpacing ? double((*flySpacing)[i]) : s.spacing;
}

// Steps 1 and 2 of a round. Per-fly spacings exist only on the host.
void surveyAndDecide(const PopulationSettings& s, const CellGrid& grid, const Swarm& swarm, uint64_t round,
                     ComputeDevice* dev, int threads, const std::vector<float>* flySpacing, PopulationSurvey& survey,
                     std::vector<uint8_t>& decision) {
  if (dev && !flySpacing) {
    surveyOpenCL(*dev, s, grid, swarm.position, swarm.normal, survey);
    decideOpenCL(*dev, s, grid, swarm.position, survey.density, round, decision);
  } else {
    surveyReference(s, grid, swarm.position, swarm.normal, survey, threads, flySpacing);
    decideReference(s, grid, swarm.position, survey.density, round, decision, threads, flySpacing);
  }
}

// The first tangent axis of a split fly's tries: the push (away from the
// neighbours) or, where no side is emptier (a lone fly, a symmetric
// lattice), a direction from the fly's own random numbers. Unit.
Vec3d splitAxis(const PopulationSettings& s, const PopulationSurvey& survey, uint64_t round, uint32_t i,
                const Vec3d& ni) {
  Vec3d t1(survey.push[i]);
  if (t1.length() < 0.1 * std::max(1.0, double(survey.density[i]))) {
    const uint64_t counter = (round << 33) | (uint64_t(i) << 1);
    const double a = 2.0 * M_PI * uniform01(s.seed, s.stream ^ 0x5bd1e995ULL, counter);
    Vec3d e = std::abs(ni[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
    e = tangentPart(e, ni);
    e.normalize();
    t1 = e * std::cos(a) + ni.cross(e) * std::sin(a);
  }
  t1.normalize();
  return t1;
}

// Where a split fly's new fly would go: the best of its tries, or !ok.
struct SplitCandidate {
  Vec3f p, n;
  bool ok = false;
};

// Six tries around the fly, h·0.85 out (the centre of a square lattice's
// cell is 0.8h from its corners at the lattice spacing the brute-force start
// gives): the one farthest from every fly that stays wins. A pure function
// of the parent, so the candidates are found in parallel.
SplitCandidate splitCandidate(const PopulationSettings& s, const Volume& vol, const CellGrid& grid,
                              const Swarm& swarm, const PopulationSurvey& survey,
                              const std::vector<uint8_t>& decision, uint64_t round, uint32_t i, double h) {
  const double voxel = vol.meanVoxelInWindow();
  const Vec3d p(swarm.position[i]), ni(swarm.normal[i]);
  const Vec3d t1 = splitAxis(s, survey, round, i, ni);
  const Vec3d t2 = ni.cross(t1);
  SplitCandidate cand;
  double bestClear = -1.0;
  for (int k = 0; k < kSplitTries; ++k) {
    const double a = 2.0 * M_PI * k / kSplitTries;
    Vec3d q = clampToWindow(p + (t1 * std::cos(a) + t2 * std::sin(a)) * (s.splitReach * h), vol.windowExtent());
    const Vec3d g = reproject(vol, q, s.iso, 1.0, 6, 0.5 * h);
    Vec3d gq;
    const double fq = vol.surfaceSample(q, gq);
    const double gl = gq.length();
    const double err = gl > 0 ? std::abs(fq - s.iso) / gl / voxel : 1e30;
    // On the surface, and not fallen back onto its parent (a speck
    // smaller than h has no room for a second fly).
    if (!(err < 0.25 && (q - p).length() > 0.25 * h)) continue;
    double clear2 = 4.0 * h * h;
    grid.forEachNear(Vec3f(q), [&](uint32_t j, const Vec3f& r) {
      if (decision[j] != kRemove) clear2 = std::min(clear2, double((Vec3f(q) - r).lengthSqr()));
    });
    if (clear2 <= bestClear) continue;
    bestClear = clear2;
    cand.ok = true;
    cand.p = Vec3f(q);
    cand.n = Vec3f(normalFromGradient(g, ni));
  }
  return cand;
}

// The new flies accepted so far, hashed by cells of the largest clearance
// (0.75h), so each candidate compares with the few in the 27 cells around it.
class AcceptedFlies {
 public:
  explicit AcceptedFlies(double cell) : cell_(cell) {}

  bool clearOf(const Vec3f& p, double clear2) const {
    bool clear = true;
    for (int dz = -1; clear && dz <= 1; ++dz)
      for (int dy = -1; clear && dy <= 1; ++dy)
        for (int dx = -1; clear && dx <= 1; ++dx) {
          auto it = flies_.find(key(p, dx, dy, dz));
          if (it == flies_.end()) continue;
          for (const Vec3f& a : it->second) clear = clear && (a - p).lengthSqr() >= clear2;
        }
    return clear;
  }
  void add(const Vec3f& p) { flies_[key(p, 0, 0, 0)].push_back(p); }

 private:
  uint64_t key(const Vec3f& p, int dx, int dy, int dz) const {
    return (uint64_t(int64_t(std::floor(p[0] / cell_)) + dx) & 0x1fffff) |
           ((uint64_t(int64_t(std::floor(p[1] / cell_)) + dy) & 0x1fffff) << 21) |
           ((uint64_t(int64_t(std::floor(p[2] / cell_)) + dz) & 0x1fffff) << 42);
  }

  double cell_;
  std::unordered_map<uint64_t, std::vector<Vec3f>> flies_;
};

// Acceptance in parent order: away from every fly that stays and from every
// new fly accepted before it by 0.75h, well over the clump distance of
// decide (h/2): else a fly across a sheet about h/2 thick would be removed
// and put back every round. Clears keep[] for the flies of components
// smaller than h; returns the accepted candidates' indices.
std::vector<uint32_t> acceptCandidates(const PopulationSettings& s, const CellGrid& grid,
                                       const PopulationSurvey& survey, const std::vector<float>* flySpacing,
                                       const std::vector<uint32_t>& parents, const std::vector<SplitCandidate>& cand,
                                       std::vector<uint8_t>& keep, PopulationRoundResult& res) {
  AcceptedFlies accepted(0.75 * s.spacing);
  std::vector<uint32_t> newParents;
  for (size_t c = 0; c < cand.size(); ++c) {
    const uint32_t i = parents[c];
    const double clear2 = 0.75 * spacingOf(s, flySpacing, i) * 0.75 * spacingOf(s, flySpacing, i);
    if (!cand[c].ok) {
      // No try landed on the surface away from the fly: it sits on a
      // component smaller than h. Keep one fly there (the last, alone
      // within 2h), or none.
      if (!s.keepTiny || survey.density[i] > 0.0f) { keep[i] = 0; ++res.tinyRemoved; }
      continue;
    }
    bool clear = true;
    grid.forEachNear(cand[c].p, [&](uint32_t j, const Vec3f& q) {
      if (clear && keep[j] && (cand[c].p - q).lengthSqr() < clear2) clear = false;
    });
    if (!clear || !accepted.clearOf(cand[c].p, clear2)) continue;
    accepted.add(cand[c].p);
    newParents.push_back(uint32_t(c));
  }
  return newParents;
}

}  // namespace

PopulationRoundResult populationRound(const PopulationSettings& s, const Volume& vol, Swarm& swarm, uint64_t round,
                                      ComputeDevice* dev, int threads, const std::vector<float>* flySpacing) {
  PopulationRoundResult res;
  const size_t n = swarm.size();
  if (n == 0) return res;
  CellGrid grid;
  grid.build(swarm.position, float(2.0 * s.spacing), threads);
  PopulationSurvey survey;
  std::vector<uint8_t> decision;
  surveyAndDecide(s, grid, swarm, round, dev, threads, flySpacing, survey, decision);
  std::vector<uint32_t> parents;
  for (size_t i = 0; i < n; ++i)
    if (decision[i] == kSplit) parents.push_back(uint32_t(i));
  std::vector<SplitCandidate> cand(parents.size());
  parallelFor(parents.size(), threads, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c)
      cand[c] = splitCandidate(s, vol, grid, swarm, survey, decision, round, parents[c],
                               spacingOf(s, flySpacing, parents[c]));
  });
  std::vector<uint8_t> keep(n, 1);
  for (size_t i = 0; i < n; ++i) keep[i] = decision[i] != kRemove;
  res.removed = n - size_t(std::count(keep.begin(), keep.end(), uint8_t(1)));
  const std::vector<uint32_t> newParents = acceptCandidates(s, grid, survey, flySpacing, parents, cand, keep, res);
  swarm.compact(keep);
  const uint64_t randomStream = s.stream ^ 0x27d4eb2fULL;
  for (uint32_t c : newParents) {
    const uint64_t counter = (round << 32) | parents[c];
    swarm.add(cand[c].p, cand[c].n, uniform01f(s.seed, randomStream, counter));
  }
  res.added = newParents.size();
  return res;
}

}  // namespace vf
