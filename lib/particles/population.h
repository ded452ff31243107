// Population control (issue 12; Teem's pull does the same with its energy
// well): flies are removed where they crowd and added where they are sparse,
// so the local spacing approaches a target spacing h whatever the number of
// flies the locating step made and however the surface lies against its
// lattice. One round:
//   1. survey (per fly, OpenCL or C++): the density ρ_i = Σ_j w(|p_i−p_j|/h)
//      over flies within 2h, w(x) = (1 − x²/4)², and the tangent-plane push
//      Σ_j w·(p_i−p_j)/|p_i−p_j|, which points away from the neighbours;
//   2. decide (per fly, OpenCL or C++): with ρ_hex = 3.75, what a hexagonal
//      packing of spacing h gives, a fly is removed when ρ_i > remove·ρ_hex
//      and it is the most crowded of the flies within h, and split when
//      ρ_i < add·ρ_hex and it is the sparsest of them (ties broken by a
//      counter-based hash of (round, fly)), so no two neighbours change in
//      one round;
//   3. split flies try six places 0.85h around them, starting along the
//      push (from a random tangent direction of the counter-based stream
//      when the push vanishes), projected onto the surface, and keep the one
//      farthest from every fly; it is added when it lands on the surface,
//      away from its parent and more than 0.75h from every fly and earlier
//      new fly (so it is never a clump that decide would remove). A fly none
//      of whose tries lands on the surface away from it sits on a component
//      smaller than h: it is removed unless it is alone within 2h and
//      keepTiny is set. Host work in fly order over the few split flies.
// Everything is a function of positions, the round and the seed: the same
// result for any thread count and either path (tests).
//
// A per-fly spacing h_i ≤ h (`flySpacing`, by fly index; curvature-
// dependent density, docs/redistribution.md) replaces h in every test made
// from fly i: its density is Σ_j w(|p_i−p_j|/h_i) over flies within 2h_i,
// compared with ρ_hex as before, so the packing around i tends to spacing
// h_i; its clump, crowd and split reaches, its tries and its clearance scale
// with h_i. The grid stays at cells of 2h. C++ only: with per-fly spacings
// populationRound runs survey and decide on the host whatever `dev` is.
#pragma once
#include <cstdint>
#include <vector>

#include "particles/cell_grid.h"
#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf {

class ComputeDevice;

// ρ of a perfect hexagonal packing at spacing h: six neighbours at h, six at √3h.
constexpr double kHexDensity = 3.75;

struct PopulationSettings {
  double spacing = 0.0;   // target spacing h, window units
  double iso = 0.5;       // normalised iso-value new flies are projected to
  double addBelow = 0.9;  // split where ρ < addBelow·ρ_hex
  double removeAbove = 1.1;  // remove where ρ > removeAbove·ρ_hex
  bool keepTiny = true;   // flies of components smaller than h: keep one (true) or none
  double splitReach = 0.85;  // a split fly's tries lie this × h from it
  uint64_t seed = 1, stream = 0;
};

// Per fly, by fly index.
struct PopulationSurvey {
  std::vector<float> density;
  std::vector<Vec3f> push;
};

enum PopulationDecision : uint8_t { kKeep = 0, kRemove = 1, kSplit = 2 };

// `grid` must be built over `pos` with cell 2h.
void surveyReference(const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<Vec3f>& normal, PopulationSurvey& out, int threads,
                     const std::vector<float>* flySpacing = nullptr);
void surveyOpenCL(ComputeDevice& dev, const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                  const std::vector<Vec3f>& normal, PopulationSurvey& out);

// The tie-break key of fly i in a round.
uint64_t populationKey(const PopulationSettings& s, uint64_t round, uint32_t i);

void decideReference(const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<float>& density, uint64_t round, std::vector<uint8_t>& decision, int threads,
                     const std::vector<float>* flySpacing = nullptr);
void decideOpenCL(ComputeDevice& dev, const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                  const std::vector<float>& density, uint64_t round, std::vector<uint8_t>& decision);

struct PopulationRoundResult {
  size_t removed = 0, added = 0, tinyRemoved = 0;
};

// One whole round (survey, decide, remove, add) on `swarm`. dev null = C++.
PopulationRoundResult populationRound(const PopulationSettings& s, const Volume& vol, Swarm& swarm, uint64_t round,
                                      ComputeDevice* dev, int threads, const std::vector<float>* flySpacing = nullptr);

}  // namespace vf
