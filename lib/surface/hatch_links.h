// Hatching by linking (thesis 5.3.3, A.1.2 BLinkHatches / BDistributeLinks):
// the flies already spread evenly over the surface are chained into hatches,
// and a redistribution of five rules (figure 5.18) then tries to straighten
// the chains. Plain functions so the tests can check each rule on its own;
// the behaviours LinkHatches and DistributeLinks only wire them to a swarm.
//
// Linking: from a seed fly, a hatch grows one link at a time in both
// directions. At the current fly p_i with (corrected) preferred direction
// d_i, every unused neighbour p_j within `radius` is scored by the cosine
// between d_i and û = (p_j − p_i)/|p_j − p_i|; the best wins if within
// `maxAngle`. Eq. 5.15 records the link's error e_i and eq. 5.16 subtracts
// it from the next fly's preferred direction, d_j ← d_j − e_i (in p_j's
// tangent plane, not normalised again, so the error accumulates along the
// hatch). Printed as e_i = d_i − û that repeats the deviation (d − e = û);
// the default takes e_i = û − d_i, so the next link leans the other way and
// the hatch zig-zags about d — the pattern of figure 5.17 (see
// ErrorCorrection). A fly joins at most one hatch ("used"); a hatch stops at
// `maxLength` links or when no neighbour qualifies, and one shorter than
// `minLength` is dissolved (its flies become free again, its seed is not
// tried again).
//
// Everything is sequential in seed order and reads the neighbour grid, whose
// order is a pure function of the positions: the links never depend on
// threads.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>


#include "particles/cell_grid.h"
#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf::linking {

// Where the preferred direction comes from.
struct DirectionSource {
  bool useField = false;     // ±d1, ±d2 (SmoothField), whichever is most like the current direction
  Vec3d preferred{0, 0, 1};  // window axes, unit (when !useField)
};

// Eqs. 5.15–5.16 as printed (Literal: e = d − û, d' = d − e, which steers the
// next link along this one's deviation), with the sign that compensates
// (e = û − d: the next link leans the other way), or none.
enum class ErrorCorrection { Off, Compensate, Literal };

struct LinkSettings {
  DirectionSource direction;
  double radius = 0.0;       // neighbour radius, window units (> 0)
  int minLength = 3;         // links; shorter hatches are dissolved
  int maxLength = 20;        // links
  double maxAngle = 45.0;    // degrees between the (corrected) preferred direction and a link
  ErrorCorrection errorCorrection = ErrorCorrection::Compensate;  // eqs. 5.15–5.16
  double maxError = 1.0;     // the accumulated error is kept at most this long (unit directions)
  bool sameSideOnly = true;  // never link flies whose normals face apart (the two sides of a thin sheet)
};

struct LinkStats {
  size_t hatches = 0;
  size_t linkedFlies = 0;
  double meanLinks = 0.0;       // links per hatch
  double meanLinkLength = 0.0;  // window units
  double meanAngle = 0.0;       // degrees between links and their preferred (uncorrected) direction
};

// Unit tangent v at a point with unit normal n: (I − n⊗n) v normalised, or
// zero when v is (nearly) along n.
Vec3d tangentUnit(const Vec3d& v, const Vec3d& n);

// The preferred direction at a fly (unit, in its tangent plane, signed like
// `current` when that is non-zero): the fixed direction projected, or the
// one of ±d1, ±d2 most like `current` (d1 when current is zero). Zero when
// undefined (fixed direction along the normal, empty field).
Vec3d preferredAt(const DirectionSource& src, const Vec3d& normal, const Vec3f* d1, const Vec3f* d2,
                  const Vec3d& current);

// Links the flies into hatches: `link` gets {prev, next} per fly (−1 none).
// `order` is the seed order (every fly once); `grid` holds `pos` in cells of
// at least `s.radius`. d1/d2 are needed when s.direction.useField.
LinkStats linkHatches(const LinkSettings& s, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                      const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const CellGrid& grid,
                      const std::vector<uint32_t>& order, std::vector<LinkPair>& link);

// The same figures for an existing set of links (after DistributeLinks).
LinkStats measureLinks(const DirectionSource& src, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                       const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const std::vector<LinkPair>& link);

// Checks the links form simple chains: prev/next agree both ways, no fly
// links to itself, no cycles. Returns false (and says why) otherwise.
bool linksAreChains(const std::vector<LinkPair>& link, std::string* why = nullptr);

// ---- The five redistribution rules of figure 5.18, as displacements of p_i.

// Line straightening: ½(p_j + p_k) − p_i, p_j = prev(p_i), p_k = next(p_i).
Vec3d straighteningForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& next);
// Field alignment: d_j |r_ji| − r_ji, r_ji = p_i − p_j, p_j = prev(p_i), d_j
// its (unit) field direction: towards the line through p_j along d_j.
Vec3d alignmentForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& dPrev);
// Fold prevention: r_ij − r_jk, r_ij = p_j − p_i, r_jk = p_k − p_j, with
// p_j = prev(p_i), p_k = prev(p_j): pushes p_i towards p_k's mirror image
// through p_j, opening a fold.
Vec3d foldForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& prevPrev);
// Segment length preservation: (|r_ij| − σ′) r_ij/|r_ij|, r_ij = p_j − p_i,
// for one linked neighbour p_j.
Vec3d lengthForce(const Vec3d& pi, const Vec3d& pj, double targetLength);

struct DistributeLinksSettings {
  DirectionSource direction;
  double sigma = 0.0;        // separation radius (DistributeFloaters' σ)
  double rate = 0.5;         // separation: diagonal Newton gain, as DistributeFloaters
  double stiffnessFloor = 0.5;
  double targetLength = 0.0; // σ′, window units
  double separation = 1.0, straightening = 0.5, alignment = 0.25, folding = 0.25, length = 0.25;  // rule weights
  double maxStep = 0.0;      // longest move per step, window units
  double iso = 0.5, damping = 0.5;
  int reprojections = 1;
  bool sameSideOnly = false;
};

struct DistributeLinksResult {
  double meanMotion = 0.0;
};

// Separation (rule 1): the DistributeFloaters displacement of fly i, the
// Meyer repulsion in a diagonal Newton step (pairRepulsion,
// particles/pair_energy.h), not yet projected or limited.
Vec3d separationForce(const DistributeLinksSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                      const std::vector<Vec3f>& normal, size_t i);

// The weighted sum of the five rules for fly i (window units, unprojected).
Vec3d linkRulesForce(const DistributeLinksSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<Vec3f>& normal, const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2,
                     const std::vector<LinkPair>& link, size_t i);

// One Jacobi step: every fly moves by its rules' sum, in its tangent plane,
// at most maxStep, then back onto the iso-surface (eq. 4.6). Reads only `pos`
// and `normal`; writes newPos/newNormal; static chunks, so independent of
// the thread count.
DistributeLinksResult distributeLinksStep(const DistributeLinksSettings& s, const Volume& vol, const CellGrid& grid,
                                          const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                                          const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2,
                                          const std::vector<LinkPair>& link, std::vector<Vec3f>& newPos,
                                          std::vector<Vec3f>& newNormal, int threads);

}  // namespace vf::linking
