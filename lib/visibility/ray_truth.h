// Ground truth for particle visibility (thesis 5.1, hidden-surface removal),
// against which the cone-splatting filter is measured: the iso-surfaces are
// meshed with openvdb::tools::volumeToMesh and every candidate particle casts
// one Embree occlusion ray towards the eye. Cost: meshing and the BVH build
// grow with the surface area (bonsai iso 50: 0.68 M triangles, about 0.25 s
// to mesh and 0.3 s to build on one core), then 2-3 M rays/s per core. The mesh lies
// within a few hundredths of a voxel of the trilinear surface that particles
// sit on (median 0.02, 95% under 0.1 voxel on the head phantom), and it stops
// at the data's box as Volume::value's clamped sampling does: no caps where
// a surface meets the border. Features thinner than a voxel may be thinned or
// missing (0.5% of bone points on the head phantom) and sub-voxel wiggles are
// smoothed, which is what limits agreement with the trilinear surface at
// grazing angles. A ray starts `tolerance` window units from its particle so
// that the particle's own surface cannot hide it; see defaultTruthTolerance.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "render/camera.h"
#include "volume/volume.h"

namespace vf {

// The iso-surfaces of a volume (one or more normalised iso-values) as one
// triangle mesh in window coordinates, in one Embree scene. An iso-value that
// crosses no voxel edge adds no triangles; a scene with none hides nothing.
class IsoSurfaceTruth {
 public:
  // threads: 0 = all cores; it bounds meshing and the BVH build, and no
  // answer depends on it. Throws BadInput for a non-finite iso-value,
  // Internal when Embree fails.
  IsoSurfaceTruth(const Volume& v, const std::vector<double>& isoNormalised, int threads = 1);
  ~IsoSurfaceTruth();
  IsoSurfaceTruth(const IsoSurfaceTruth&) = delete;
  IsoSurfaceTruth& operator=(const IsoSurfaceTruth&) = delete;

  size_t triangleCount() const { return triangles_; }
  double meshSeconds() const { return meshSeconds_; }
  double bvhSeconds() const { return bvhSeconds_; }

  // Per particle: 1 when nothing of the surfaces lies on the segment from
  // the particle towards the eye, starting `tolerance` window units away from
  // it; else 0. Only particles with candidate[i] != 0 cast rays (the others
  // get 0). Perspective: the segment ends at the eye; orthographic: it is
  // unbounded. The result does not depend on `threads` (0 = all cores).
  // Throws BadInput for a negative or non-finite tolerance.
  std::vector<uint8_t> visible(const std::vector<Vec3f>& position, const std::vector<uint8_t>& candidate,
                               const Camera& cam, double tolerance, int threads) const;

 private:
  struct Embree;
  std::unique_ptr<Embree> rt_;
  size_t triangles_ = 0;
  double meshSeconds_ = 0.0, bvhSeconds_ = 0.0;
};

// kTruthToleranceVoxels × Volume::meanVoxelInWindow(). Chosen by the sweep
// in tests/test_ray_truth.cpp (RayTruthTolerance): front-facing points on the
// head phantom's skin and bone, bonsai iso 50 and LIDC2 iso 180, six views,
// judged against a reference that samples the trilinear field every 0.05
// voxel over each ray's first 6 voxels. Shorter offsets let a point's own
// mesh hide it at grazing angles (falsely hidden: 0.4-4.8% at 0.25 voxel);
// longer ones step over occluders just in front of it (falsely seen grows by
// 0.1-1.6 points per voxel). Total disagreement is least between 0.75 and 1
// voxel on all four (0.80, 0.46, 1.74, 3.08% at 1 voxel, each within 0.05 of
// the minimum); 1 voxel is taken because it keeps falsely hidden under 0.25%
// (under 0.8% at n·e < 0.1), and falsely hidden grazing flies are exactly what
// a comparison of filters would otherwise blame on the filter.
constexpr double kTruthToleranceVoxels = 1.0;
double defaultTruthTolerance(const Volume& v);

}  // namespace vf
