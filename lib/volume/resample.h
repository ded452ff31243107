// Putting a volume into another's frame. The kernels and the window
// coordinates of every stage assume one lattice per scene (window = index
// times spacing, no offset), so a scene's first volume sets the frame and a
// volume on any other grid is sampled at the patient-space point (LPS mm) of
// every frame voxel. Grids that already agree are used as they are.
#pragma once
#include <array>
#include <string>

#include "core/geometry.h"
#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

class Volume;

// The patient (LPS, mm) position of voxel `ijk` of `data`.
Vec3d voxelToPatient(const VoxelData& data, const Vec3d& ijk);
// Continuous voxel index of patient point `lps` in `data`'s grid.
Vec3d patientToVoxel(const VoxelData& data, const Vec3d& lps);

// Axis-aligned patient box of the voxel centres.
struct PatientBox {
  Vec3d lo{0.0}, hi{0.0};
  bool overlaps(const PatientBox& o) const;
  std::string describe() const;  // "x -12..140, y .. mm"
};
PatientBox patientBox(const VoxelData& data);
PatientBox patientBox(const Volume& v);

// Whether `data` lies on `frame`'s lattice (dims, spacing, origin, axes in
// the patient frame) within a hundredth of a voxel.
bool sameLattice(const VoxelData& data, const Volume& frame);

enum class Interpolation { Trilinear, Nearest };
// `data` sampled on `frame`'s lattice: raw values, `data`'s type and format
// range (so iso-values mean what they meant), `outside` where a frame voxel
// lies outside `data`'s grid. Checks the result's size against `limits`.
VoxelData resampleOnto(const VoxelData& data, const Volume& frame, Interpolation how, float outside,
                       const ResourceLimits& limits, const std::string& what, int threads = 0);

}  // namespace vf
