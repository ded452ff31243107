// Hatches traced over the iso-surface from the flies (thesis 5.3): choose a
// direction, project it onto the tangent plane (⊥ the gradient at the current
// point), step, repeat. Each hatch is centred on its fly — half its segments
// each way — so it stays within reach of the fly's visibility cone, the
// constraint 5.3 states; each segment is linked to the fly nearest its
// midpoint, and a visualiser draws only the segments whose fly the view sees.
//
// Directions: one preferred direction for every hatch (the wood-engraving
// look of figures 5.12-5.13), or the flies' smoothed cross-field d1/d2
// (5.3.2): at each step the field is the distance-weighted average over the
// flies around the current point of whichever of ±d1, ±d2 is most like the
// current direction. The second direction of a cross-hatch is n × d for a
// preferred direction, d2 for the field.
//
// The thesis does not pull traced points back onto the surface (errors "not
// large enough to cause noticeable artifacts"); `reproject` does, with one
// Newton step on the volume after every segment, and tests measure the
// difference (docs/hatching.md).
#pragma once
#include <cstdint>
#include <vector>

#include <functional>

#include "particles/cell_grid.h"
#include "view/camera.h"
#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf {

class FlyDomain;

class CurvatureField;

// Contours (5.3.4) are traced the same way, with a direction that depends on
// the view: `Silhouette` keeps n·e constant using the curvature at every
// point (eq 5.22, written as d = n × (κ1(k1·e)k1 + κ2(k2·e)k2), the same line
// whatever the sign conventions of κ and the frame's handedness), `IsoDepth`
// keeps the depth constant, d = n × e (eq 5.24).
struct HatchSettings {
  enum class Direction { Preferred, Field, Silhouette, IsoDepth };
  int segments = 10;
  double length = 0.005;        // per segment, window units (Table 6.2)
  Direction direction = Direction::Preferred;
  bool useField = false;        // d1/d2 (Direction::Field), kept for callers that set it
  Vec3d preferred{0, 0, 1};     // window axes, unit
  bool reproject = true;
  double fieldRadius = 0.0;     // window units; 0 = 1.5 particle spacings
  const Camera* camera = nullptr;            // Silhouette, IsoDepth
  const CurvatureField* curvature = nullptr;  // Silhouette
  // Which flies a segment may be linked to (default: any).
  std::function<bool(uint32_t)> linkable;
  // The swarm's region and clips: a trace stops where it would leave them.
  const FlyDomain* domain = nullptr;
  // Silhouette: start each piece on the silhouette itself (n·e = 0),
  // reached along the surface from its fly, so the pieces of one silhouette
  // lie on one line instead of a band of parallel ones.
  bool snapToSilhouette = false;
  // Snapped silhouettes: where a face of the data box cuts the surface and
  // looks away from the eye, the cut is the outline (traceCut).
  bool cutOutlines = false;
  // Direction::Field: where the flies' field reliability ρ is low (flat
  // faces, spheres, saddles) the curvature directions are noise and the
  // smoothed field swirls; there the field blends towards this direction,
  // projected onto the tangent plane, so a flat face gets parallel hatches.
  struct Fallback {
    enum class Kind { None, Vector, ViewUp };
    Kind kind = Kind::None;
    // Vector: window axes, unit; `second` (⟂ vector) takes over where the
    // surface faces along `vector`. ViewUp reads the camera's up and right.
    Vec3d vector{0, 0, 1}, second{1, 0, 0};
    // The neighbourhood's mean ρ at and above which the field is used
    // alone; below it the blend falls linearly to the fallback at ρ = 0.
    double rhoFull = 0.25;
  } fallback;
  // Preferred and Field: a hatch stops where the surface normal has turned
  // by more than this from its fly's (degrees; 0 = no limit), so hatches
  // near an edge end at it instead of growing a fringe over it.
  double maxTurnDegrees = 0.0;
};

constexpr double kDefaultMaxTurnDegrees = 30.0;

// Reprojection is refused, and the trace ends, where the gradient is below
// kGradientFloor of the gradient at the hatch's own fly, where the Newton
// step would move the point by more than kMaxReprojectStep segment lengths,
// or where the point is still more than kReprojectToleranceVoxels off the
// surface after it: on noisy scans low-gradient specks otherwise fling a
// point far away and the hatch draws a long straight stroke there.
constexpr double kGradientFloor = 0.1;
constexpr double kMaxReprojectStep = 0.5;
constexpr double kReprojectToleranceVoxels = 0.5;

// Snapped silhouette segments link to a shown fly within this many particle
// spacings (the field and everything else use the field radius).
constexpr double kSilhouetteLinkSpacings = 3.0;

class HatchTracer {
 public:
  // `iso` is the normalised iso-value the flies lie on (Swarm::isoNormalised).
  HatchTracer(const Swarm& swarm, const Volume& volume, double iso, const HatchSettings& s, double spacing,
              int threads);

  struct Hatch {
    std::vector<Vec3d> points;       // segments + 1 points, window coordinates (fewer if the field ran out)
    std::vector<int32_t> segmentFly;  // per segment, the nearest fly; -1 if none within the field radius
    size_t start = 0;                 // index of the fly's own position in points
  };
  // The hatch through fly i along its first (second = false) or second direction.
  Hatch trace(size_t fly, bool second) const;
  // The same from the fly itself, whatever snapToSilhouette says.
  Hatch traceAtFly(size_t fly, bool second) const;
  // Silhouettes: where a face of the data box within `reach` of fly i cuts
  // the surface and looks away from the eye, the cut is the outline (a
  // capped surface turns onto the face there); the piece along it through
  // the fly's nearest point of the cut. Empty where there is none.
  Hatch traceCut(size_t fly, double reach) const;

  // |F(p) − iso| / |∇F(p)| in voxels: how far a point lies off the surface.
  double surfaceDistanceVoxels(const Vec3d& p) const;
  double radius() const { return radius_; }

 private:
  bool startDirection(size_t fly, bool second, Vec3d& d) const;
  // The point where n·e = 0 reached from p along the surface (within
  // `reach`); Failed when the walk cannot follow the surface (a crease).
  // AtCut: the walk reached a face of the data box where the cut is the
  // outline (`out` on the face, `cutAxis` its axis).
  enum class Snap { Found, OutOfReach, Failed, AtCut };
  Snap silhouettePoint(const Vec3d& p, double reach, Vec3d& out, int& cutAxis) const;
  Hatch traceAlongCut(const Vec3d& at, int axis) const;
  // The axis of the data box's face the segment inside → outside leaves
  // through (-1: none); that face's outward normal at p; where the segment
  // meets its plane.
  int exitAxis(const Vec3d& inside, const Vec3d& outside) const;
  Vec3d outwardNormal(const Vec3d& p, int axis) const;
  Vec3d onPlane(const Vec3d& inside, const Vec3d& outside, int axis) const;

  Hatch traceFrom(const Vec3d& start, const Vec3d& d, bool second) const;
  bool fieldDirection(const Vec3d& p, bool second, const Vec3d& current, Vec3d& d) const;
  // The fallback direction (unit, tangent) at a point of unit normal n.
  Vec3d fallbackDirection(const Vec3d& n) const;
  // How far the field may be trusted at p: the distance-weighted mean ρ of
  // the flies within the field radius over fallback.rhoFull, at most 1;
  // negative where no fly is near.
  double fieldTrust(const Vec3d& p) const;
  double reliability(uint32_t fly) const;  // ρ clamped to 0..1, 0 if not finite
  // The trust from the weights of the flies around and their ρ-weighted
  // sum: the mean ρ over fallback.rhoFull, at most 1; -1 with no weight.
  double trustOf(double weight, double weightedRho) const;
  bool tangent(const Vec3d& p, const Vec3d& d, Vec3d& out) const;
  // One Newton step onto the surface into `out`; false where it is no
  // step onto the surface (see kMaxReprojectStep). With `keepAxis` the step
  // keeps p's coordinate on that axis (a face of the data box) and must
  // stay inside the data.
  bool pullToSurface(const Vec3d& p, double gradientFloor, Vec3d& out, int keepAxis = -1) const;
  // A hatch of the points walked from `start` forward and backward, each
  // segment linked to its nearest fly.
  Hatch assemble(const Vec3d& start, const std::vector<Vec3d>& fwd, const std::vector<Vec3d>& bwd) const;
  int32_t nearestFly(const Vec3d& p) const;
  bool insideData(const Vec3d& p) const;  // within the volume's window box
  bool fixedDirection(const Vec3d& p, bool second, Vec3d& d) const;
  bool viewDirection(const Vec3d& p, Vec3d& d) const;
  bool direct(const Vec3d& p, bool second, const Vec3d& current, Vec3d& d) const;
  void walk(Vec3d p, Vec3d d, bool second, int steps, double gradientFloor, const Vec3d& startNormal,
            std::vector<Vec3d>& out) const;

  const Swarm& swarm_;
  const Volume& volume_;
  double iso_;
  HatchSettings s_;
  double radius_;
  double linkRadius_ = 0;  // nearestFly's reach: radius_, wider for snapped silhouettes
  double minTurnCosine_ = -2;  // cos(maxTurnDegrees); below −1 = no limit
  CellGrid grid_;
};

}  // namespace vf
