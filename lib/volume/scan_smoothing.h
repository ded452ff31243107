// Smoothing a scan before anything samples it (a scan volume's `smooth_mm`,
// docs/scan-smoothing.md): a Gaussian of σ = smooth_mm patient millimetres,
// the same width along every axis whatever the voxel shape, so a scan with
// thick slices is smoothed along its slices by as many voxels as it takes.
// Along index axis a the blur is σ / spacing[a] voxels (the separable
// Gaussian of volume/blurred_volume.h, edge values replicated outside); the
// smoothed values replace the scan's, so location, redistribution,
// visibility, contours and every swarm on the volume see one smoothed scan.
//
// The normalisation range (VoxelData::formatRange: the type's range for
// integer files, the data range for floating-point ones) is fixed from the
// raw values before they are smoothed, so iso-values (raw, normalised or %)
// keep their meaning; the data range a Volume reports afterwards is that of
// the smoothed values (a Gaussian's weights are positive and sum to 1, so
// it lies inside the raw range).
//
// The result does not depend on the thread count.
#pragma once
#include <array>
#include <string>

#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

// The blur along each index axis, in voxels of that axis: σmm / spacing[a].
std::array<double, 3> smoothingSigmaVoxels(const openvdb::math::Vec3d& spacing, double sigmaMm);

// Bytes smoothing a scan of `voxels` needs at its peak: the raw values and
// the blur's two working copies, 4 bytes a voxel each.
double scanSmoothingBytes(size_t voxels);

struct ScanSmoothing {
  std::array<double, 3> sigmaVoxels{};  // along each index axis
  double seconds = 0.0;                 // the blur's time
};

// Replaces data.values by their Gaussian of σ = sigmaMm world units (mm for
// scans) along every axis; sigmaMm = 0 leaves the data untouched (the bytes
// stay identical). formatRange is fixed first (finaliseRanges). BadInput
// naming `where` and 'smooth_mm' when sigmaMm is negative or not finite, or
// when the blur would not fit under limits' --max-memory.
ScanSmoothing smoothScan(VoxelData& data, double sigmaMm, const ResourceLimits& limits, const std::string& where,
                         int threads = 0);

// `volumeflies info`'s advice for anisotropic scans: when the coarsest
// spacing is more than kAnisotropyForSmoothing times the finest (thick
// slices against the in-plane pixels), smooth_mm = the coarsest spacing, a
// Gaussian as wide as the slice period, which leaves exp(-2π²) ≈ 3e-9 of
// the staircase's fundamental (and whose half-maximum width, 2.35 slices,
// spans the terraces' ramps); 0 otherwise.
// 1.2: a 4×4×5 mm MRI (1.25×) already draws terrace rings (issue 32 §4).
constexpr double kAnisotropyForSmoothing = 1.2;
struct SmoothingSuggestion {
  double anisotropy = 1.0;  // coarsest / finest spacing
  double smoothMm = 0.0;    // 0 = no smoothing suggested
  int sliceAxis = 2;        // the coarsest axis (0, 1, 2)
};
SmoothingSuggestion suggestScanSmoothing(const openvdb::math::Vec3d& spacing);
// One line for `info`'s text output ("" when no smoothing is suggested).
std::string describeSmoothingSuggestion(const SmoothingSuggestion& s, const openvdb::math::Vec3d& spacing);

}  // namespace vf
