// A smooth surface for a set of labels: the field a derived volume holds
// (scene [[volume]] with `from`), 0..1 with its 0.5 level on the surface.
//
// The Gaussian-blurred indicator the plain approach takes keeps voxel
// terraces at σ = 1 (on a label sphere of radius 20 voxels, 0.155 voxel
// from the true sphere and normals 7.2° off radial, p95) and shrinks curved
// parts by about σ²/R. So the signed distance to the labels is smoothed
// instead, by passes of Gaussian twicing (2G − G∘G, which leaves spheres
// and planes where they are to fourth order in σ), each followed by putting
// back every voxel on the side of the surface its label says: the surface
// stays within half a voxel of the label boundary everywhere (thin vessels
// survive) and loses its terraces. docs/labels.md has the figures.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

enum class LabelSmoothing {
  Constrained,  // the default: signed distance, twicing passes, kept to the labels
  Blur,         // the indicator blurred by σ (terraced and shrunk at small σ)
};

// Values on `labels`' grid, x fastest. `sigma` is per axis in voxels;
// all zero gives the unsmoothed (terraced) surface halfway between voxels.
std::vector<float> labelSurfaceField(const VoxelData& labels, const std::vector<int64_t>& values,
                                     const std::array<double, 3>& sigma, LabelSmoothing how,
                                     const ResourceLimits& limits, const std::string& what, int threads = 0);

// Twicing passes the constrained smoothing runs.
constexpr int kLabelSmoothingPasses = 12;

}  // namespace vf
