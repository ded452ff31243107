// The one volume type every stage reads. The authoritative store is an
// openvdb::FloatGrid of values normalised to 0..1 over the format's range
// (thesis A.1, VolumeManager), carrying the file's index-to-world transform.
// A dense x-fastest copy of the same values backs the per-particle hot paths
// and the OpenCL kernels, which need one flat buffer; tests check the two
// agree.
//
// Positions are given in the thesis's unit-cube *window*: index i along axis a
// maps to i * spacing[a] / L, where L is the largest physical extent, so the
// longest axis spans 0..1 and non-isotropic voxels are scaled uniformly. Δx and
// step sizes are fractions of this window.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "volume/voxel_data.h"

namespace vf {

// An iso-value as the user wrote it: raw file units, normalised 0..1, a
// percentage of the format's range (thesis B.1.1), or named from the scan's
// own histogram as `info` prints it: "otsu" is the background | first
// tissue boundary (the outer surface; NamedIsoValues::outer), "otsu:K"
// boundary K of the 4-class thresholds, "suggested:N" the N-th suggested
// iso-value. A named one needs no per-scan
// setting, so one scene serves a cohort of CT and MRI in any storage type.
struct IsoValue {
  enum class Unit { Raw, Normalised, Percent, Otsu, Suggested } unit = Unit::Raw;
  double value = 0.0;  // Otsu: 0 ("otsu") or K; Suggested: the 1-based N
  // Parses "50", "50 raw", "19.6%", "0.196 normalised", "otsu", "otsu:2",
  // "suggested:3". Throws BadInput.
  static IsoValue parse(const std::string& text);
  bool named() const { return unit == Unit::Otsu || unit == Unit::Suggested; }
  std::string describe() const;
};

// The iso-values a volume's histogram names (volume/histogram.h).
struct NamedIsoValues;

class CubicField;  // volume/cubic_field.h

// How the field the flies live on is reconstructed from the voxels (a scan
// table's `interpolation`, docs/scan-smoothing.md): the trilinear
// interpolant with central-difference gradients (value(), gradient()), or
// the interpolating Catmull–Rom tricubic with its analytic gradient
// (CubicField). Only the surface*() samplers below follow it: location,
// reprojection and the flies' normals; everything else samples trilinearly.
enum class SurfaceInterpolation { Linear, Cubic };

class Volume {
 public:
  explicit Volume(VoxelData data);
  ~Volume();
  Volume(Volume&&) noexcept;
  Volume& operator=(Volume&&) noexcept;

  // The grid type is opaque here so that including volume.h stays cheap;
  // volume_grid.h gives the full type. Also the volume's identity for
  // caches of derived data (blurred copies, device uploads): shared by copies
  // of one Volume, and a cache that keeps it as a weak_ptr (compared with
  // std::owner_less) never mistakes a later volume for one that has gone.
  const std::shared_ptr<const void>& gridHandle() const { return grid_; }

  const std::array<size_t, 3>& dims() const { return dims_; }
  const Vec3d& spacing() const { return spacing_; }
  const Vec3d& origin() const { return origin_; }
  const openvdb::math::Mat3d& direction() const { return direction_; }
  // Rotation from window axes to the LPS patient frame (the direction matrix
  // with the file's space converted to LPS): the camera views data in this
  // frame, so anatomy is upright whatever the file's axis order.
  const openvdb::math::Mat3d& patientRotation() const { return patient_; }
  ScalarType type() const { return type_; }
  const std::string& source() const { return source_; }
  // Data range in raw units, and the range used for normalisation.
  std::array<double, 2> rawRange() const { return rawRange_; }
  std::array<double, 2> formatRange() const { return formatRange_; }

  double toNormalised(double raw) const;
  double toRaw(double normalised) const;
  // A named iso-value the scan does not have (suggested:5 of 3) → BadInput
  // naming `where`.
  double isoNormalised(const IsoValue& iso, const std::string& where = "") const;
  // Normalised iso-value outside the data range → BadInput naming `where`.
  double checkedIso(const IsoValue& iso, const std::string& where) const;
  // What a scene's iso-value came to, for progress lines and summaries:
  // "28.5 raw", "50% = 127.5 raw", "otsu:1 = 28.5 raw (Otsu: class 1 | 2 of 4 ...)".
  std::string describeIso(const IsoValue& iso) const;
  // The Otsu thresholds and suggestions of this volume's histogram, as
  // `info` finds them: computed on first use (one pass over the voxels).
  const NamedIsoValues& namedIsoValues() const;

  // Window geometry: extent of the data in window units (largest axis = 1)
  // and the window length of one voxel along each axis.
  const Vec3d& windowExtent() const { return windowExtent_; }
  const Vec3d& voxelInWindow() const { return voxelWindow_; }
  double windowLength() const { return windowLength_; }  // world units per window unit
  double meanVoxelInWindow() const;
  Vec3d windowToIndex(const Vec3d& w) const;
  Vec3d indexToWindow(const Vec3d& ijk) const;
  Vec3d windowToWorld(const Vec3d& w) const;
  // Through the grid's index-to-world transform (spacing, origin, orientation).
  Vec3d worldToWindow(const Vec3d& world) const;
  // The patient frame (LPS, mm) every volume of a scene shares: the file's
  // world frame converted to LPS. Regions, clips and labels are given here.
  Vec3d windowToPatient(const Vec3d& w) const;
  Vec3d patientToWindow(const Vec3d& lps) const;
  // The file's world frame ("LPS", "RAS", "LAS").
  const std::string& space() const { return space_; }
  // Bytes this volume holds (dense copy and OpenVDB grid), for memory checks.
  double bytes() const;

  // Trilinear sampling in window coordinates, clamped to the grid so any
  // position is safe. gradient() is d(value)/d(window) by central differences
  // of the interpolant, one voxel apart.
  float value(const Vec3d& w) const;
  float valueAtWorld(const Vec3d& world) const { return value(worldToWindow(world)); }
  Vec3d gradient(const Vec3d& w) const;
  // The same over ±halfStep voxels instead of ±1: the slope of the
  // interpolated field right at w, the surface the flies lie on.
  Vec3d gradient(const Vec3d& w, double halfStep) const;
  // Sampling in continuous index coordinates (the hot-path primitive).
  float valueIndex(double x, double y, double z) const;

  const std::vector<float>& dense() const { return dense_; }

  // The field location and reprojection place flies on. Linear: exactly
  // value(), valueIndex() and gradient() (the same numbers). Cubic: the
  // Catmull–Rom tricubic of the voxels and its analytic gradient (taps
  // outside the grid take the edge value), computed in double.
  void setSurfaceInterpolation(SurfaceInterpolation how);
  SurfaceInterpolation surfaceInterpolation() const { return cubic_ ? SurfaceInterpolation::Cubic : SurfaceInterpolation::Linear; }
  double surfaceValue(const Vec3d& w) const;
  double surfaceValueIndex(double x, double y, double z) const;
  Vec3d surfaceGradient(const Vec3d& w) const;
  // Value at w, and the gradient there into g: one pass over the taps.
  double surfaceSample(const Vec3d& w, Vec3d& g) const;

 private:
  std::shared_ptr<const void> grid_;
  std::vector<float> dense_;
  std::array<size_t, 3> dims_{};
  Vec3d spacing_, origin_;
  openvdb::math::Mat3d direction_, patient_;
  ScalarType type_ = ScalarType::Float32;
  std::string source_, space_ = "LPS";
  std::array<double, 2> rawRange_{}, formatRange_{};
  Vec3d windowExtent_, voxelWindow_, indexPerWindow_;
  double windowLength_ = 1.0;
  // Set for SurfaceInterpolation::Cubic; reads dense_, whose buffer moves
  // with the volume.
  std::shared_ptr<const CubicField> cubic_;
  struct NamedIsoCache;
  std::shared_ptr<NamedIsoCache> named_;
};

}  // namespace vf
