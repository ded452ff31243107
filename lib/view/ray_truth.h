// Ground truth for particle visibility (thesis 5.1, hidden-surface removal),
// against which the cone-splatting filter is measured: is a particle's point
// of the trilinear iso-surface (the surface particles sit on) hidden from
// the eye by any of the scene's iso-surfaces? Per candidate particle:
//
// 1. Its surface point: the particle moved along the gradient line through
//    it (Volume::gradient) to the nearest crossing of its own iso-value (the
//    one nearest its value), within half a voxel either way, just on the
//    outside (value < iso). The answer is then a property of the surface
//    point, not of how far (up to ~0.05 voxel) the particle sits inside or
//    outside it: a grazing ray from a particle a hair inside would otherwise
//    leave the material only after 0.05 / (n.e) voxel. No crossing within
//    half a voxel (a particle farther off, or on a plateau of voxels exactly
//    at the iso-value, which count as inside): the particle as it is.
// 2. The near field: the trilinear field walked cell by cell along the line
//    of sight. In each cell the interpolant along the ray is a cubic, bounded
//    exactly, so no crossing is missed however thin. Hidden when the ray is
//    in its own iso-value's material (value >= iso, the inside of
//    volumeToMesh) `tolerance` or more from the surface point, or when
//    (value - iso) of any other iso-value changes sign. The tolerance
//    forgives the surface point's own neighbourhood: the trilinear surface
//    is only C0 and a ray leaving it at a grazing angle (n.e of a few
//    hundredths, by the smoothed gradient the particle's normal comes from)
//    can run just under it for a fraction of a voxel.
// 3. Beyond a finite near field, one Embree occlusion ray against the
//    iso-surfaces meshed with openvdb::tools::volumeToMesh, starting
//    `overlap` before the near field ends. By default the near field is 16
//    voxels: the trilinear march settles everything near the particle, where
//    the mesh is worst (grazing rays leaving their own surface), and Embree
//    the rest of the line. The mesh still misses some occluders that the
//    trilinear surface has where a ray passes within a few hundredths of a
//    voxel of a silhouette or a speck, at any distance (0.8% of front-facing
//    points on bonsai, 0.9% on LIDC2 after 16 voxels); an infinite near
//    field (check-visibility --truth trilinear) removes that too, at about
//    three times the cost.
//
// Everything stops at the data's box, as Volume::value's clamped sampling
// does: no surface closes where an iso-surface meets the border. Cost:
// meshing and the BVH build grow with the surface area (bonsai iso 50: 0.68 M
// triangles, 0.25 s to mesh and 0.4 s to build on one core); a ray costs
// 2-4 us per core with the whole line of sight walked (250 k rays in 0.4-0.55
// s on 2 cores, bonsai and LIDC2), 1.2-1.5 us with a 4-voxel near field,
// 0.4-0.5 us as a mesh ray alone (`volumeflies bench visibility` reports
// the mesh, BVH and ray times per scan: triangles, truth_rays, mrays_per_s).
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "view/camera.h"
#include "view/trilinear_ray.h"
#include "volume/volume.h"

namespace vf {

class Session;

// How one batch of truth rays is cast; lengths in window units.
struct TruthRays {
  // Own-material closer than this to the surface point, along the ray, is
  // ignored (mesh rays alone: where the ray starts).
  double tolerance = 0.0;
  // Length of the trilinear near field; may be infinite (the whole line of
  // sight within the box). 0: no near field and no surface point: one mesh
  // ray from the particle, starting `tolerance` away.
  double nearField = 0.0;
  // A mesh ray beyond a finite near field starts this much before its end.
  double overlap = 0.0;
};

// The iso-surfaces of a volume (one or more normalised iso-values) as the
// trilinear field and as one triangle mesh in window coordinates, in one
// Embree scene. An iso-value that crosses no voxel edge adds no triangles; a
// scene with none hides nothing. The volume must outlive this object, and so
// must the session, whose Embree device the scene is built on.
class IsoSurfaceTruth {
 public:
  // threads: 0 = all cores; it bounds meshing and the BVH build, and no
  // answer depends on it. Throws BadInput for a non-finite iso-value,
  // Internal when Embree fails.
  IsoSurfaceTruth(Session& session, const Volume& v, const std::vector<double>& isoNormalised, int threads = 1);
  ~IsoSurfaceTruth();
  IsoSurfaceTruth(const IsoSurfaceTruth&) = delete;
  IsoSurfaceTruth& operator=(const IsoSurfaceTruth&) = delete;

  size_t triangleCount() const { return triangles_; }
  double meshSeconds() const { return meshSeconds_; }
  double bvhSeconds() const { return bvhSeconds_; }

  // Per particle: 1 when nothing of the surfaces hides its surface point
  // from the eye, as described at the top of this file, else 0; `tolerance`
  // as in TruthRays, near field and overlap the defaults (defaultTruthRays).
  // Only particles with candidate[i] != 0 are tested (the others get 0).
  // Perspective: the line of sight ends at the eye; orthographic: it is
  // unbounded. The result does not depend on `threads` (0 = all cores).
  // Throws BadInput for a negative or non-finite tolerance.
  std::vector<uint8_t> visible(const std::vector<Vec3f>& position, const std::vector<uint8_t>& candidate,
                               const Camera& cam, double tolerance, int threads) const;
  // The same with every setting given; BadInput for a negative or NaN one
  // or an infinite tolerance or overlap. A volume with a single voxel along
  // an axis has no cells to walk: mesh rays alone, as with nearField 0.
  std::vector<uint8_t> visible(const std::vector<Vec3f>& position, const std::vector<uint8_t>& candidate,
                               const Camera& cam, const TruthRays& rays, int threads) const;

  // The surface points the near field starts from (step 1 above).
  std::vector<Vec3f> rayOrigins(const std::vector<Vec3f>& position, int threads) const;

  // What a primary ray through one pixel sees first (PrimaryHits).
  struct PrimaryHit {
    // Depth along the camera's view direction (Camera::Projected::depth) of
    // the first kept hit; +inf when the ray meets nothing it may keep.
    float depth = std::numeric_limits<float>::infinity();
    // The hit triangle's unit geometric normal (window axes; its sign follows
    // the mesh's winding, so compare |n.e|); zero on a miss.
    Vec3f normal{0.0f};
    // Depth of the first hit that `keep` refused (the surface continues
    // outside the swarm's domain there); +inf when none was refused.
    float refusedDepth = std::numeric_limits<float>::infinity();
  };
  // One primary ray per pixel centre of a width x height raster laid over
  // the camera's page from its corner, `pixel` page points per pixel: pixel
  // (u, v) looks through page point ((u + 0.5) pixel, (v + 0.5) pixel), the
  // inverse of Camera::project (from the eye along the view direction when
  // orthographic; through the page point from the eye when perspective).
  // Row-major, v down. `keep` (window coordinates; empty: keep all) refuses
  // hits outside a swarm's domain: the ray goes on past them. No near field
  // and no trilinear walk: this is the meshed surface as Embree sees it. The
  // result does not depend on `threads` (0 = all cores). A ray that enters
  // the data's box in material (the value half a voxel inside is at or
  // above an iso-value) is stopped by the box's face, a cut face: a
  // refused hit there (when `keep` keeps it), since the mesh has no caps.
  std::vector<PrimaryHit> primaryHits(const Camera& cam, int width, int height, double pixel,
                                      const std::function<bool(const Vec3d&)>& keep, int threads) const;

 private:
  struct Embree;
  std::unique_ptr<Embree> rt_;
  const Volume* volume_;
  std::vector<double> iso_;
  size_t triangles_ = 0;
  double meshSeconds_ = 0.0, bvhSeconds_ = 0.0;
};

// The defaults, in voxels (× Volume::meanVoxelInWindow()).
//
// kTruthToleranceVoxels, from RayTruthSphere.ToleranceAtTheRim: on the
// sphere phantom (convex: a point is seen exactly when n.e > 0), 0.25 voxel
// hides no front-facing point with n.e >= 0.02 and shows no back-facing one
// with n.e <= -0.05, on the surface or 0.05 voxel either side of it; 0.1
// hides front-facing ones up to n.e 0.05 (0 steeper ones too), 0.5 and 1
// show more back-facing ones down to -0.05. On the scans
// (RayTruthHybrid.Sweep) 0.1 hides 0.2-2.8% of the front-facing points more
// than 0.25 does, and 0.5 shows 0.3-3.3% more.
//
// kTruthNearFieldVoxels, from RayTruthHybrid.Sweep: against a reference that
// samples the trilinear field every 0.02 voxel along the whole line of sight
// from the same surface points, the front-facing points on the head
// phantom's skin (raw 40) and bone (150), bonsai iso 50 and LIDC2 iso 180,
// six views, 47-60 k per surface, disagree (% of them):
//                                  skin   bone  bonsai  LIDC2
//   whole line of sight            0.01   0.00   0.20    0.07
//   4-voxel near field, then mesh  0.04   0.06   1.00    1.67
//   16 voxels, then mesh (default) 0.02   0.02   0.82    0.91
//   64 voxels, then mesh           0.01   0.00   0.47    0.38
//   mesh alone from 1 voxel        1.59   0.99   4.50    9.55  (the truth before)
// The default keeps Embree in the loop (the cross-check on the
// meshed surface) at under a percent; the whole line's remainder is nearly
// all the reference's: slivers thinner than
// its step, and on bonsai sheets of zero thickness (faces between voxels
// exactly at the iso-value, which count as inside, bordered by lower ones on
// both sides) that sampling never meets. With the points moved 0.05 voxel
// along their normal, inside or outside, the default still agrees with the
// reference for the points as they were to 0.01 (phantom) to 0.35% (LIDC2).
// The overlap changes nothing measurable (0 to 1 voxel).
constexpr double kTruthToleranceVoxels = kOwnMaterialToleranceVoxels;
constexpr double kTruthNearFieldVoxels = 16.0;
constexpr double kTruthOverlapVoxels = 0.5;
// kTruthToleranceVoxels × Volume::meanVoxelInWindow().
double defaultTruthTolerance(const Volume& v);
// All three, in window units.
TruthRays defaultTruthRays(const Volume& v);

}  // namespace vf
