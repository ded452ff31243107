#include "volume/label_surface.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "core/error.h"
#include "volume/blurred_volume.h"
#include "volume/label_distance.h"

namespace vf {

std::vector<float> labelSurfaceField(const VoxelData& d, const std::vector<int64_t>& values,
                                     const std::array<double, 3>& sigma, LabelSmoothing how,
                                     const ResourceLimits& limits, const std::string& what, int threads) {
  const size_t n = d.voxelCount();
  const std::unordered_set<int64_t> want(values.begin(), values.end());
  auto inSet = [&](size_t i) { return want.count(int64_t(std::llround(d.values[i]))) != 0; };
  const bool smooth = sigma[0] > 0 || sigma[1] > 0 || sigma[2] > 0;
  std::vector<float> out(n, 0.0f);
  if (how == LabelSmoothing::Blur) {
    limits.checkMemory(what + ": the indicator of its labels", double(n) * 8.0, "a smaller label map");
    for (size_t i = 0; i < n; ++i) out[i] = inSet(i) ? 1.0f : 0.0f;
    return smooth ? gaussianBlurDense(out.data(), d.dims, sigma, threads) : out;
  }
  // The field maps signed distance (mm) to 0..1 over a ramp two voxels (or
  // two σ) wide either side, so its gradient is the same for any spacing.
  const double voxel = std::min({d.spacing[0], d.spacing[1], d.spacing[2]});
  double sigmaMm = 0.0;
  for (int a = 0; a < 3; ++a) sigmaMm = std::max(sigmaMm, sigma[size_t(a)] * d.spacing[a]);
  const double ramp = std::max(2.0 * voxel, 2.0 * sigmaMm);
  // Room around the labels for the ramp and the blur's reach.
  const LabelDistance dist(d, values, ramp + 6.0 * sigmaMm + 2.0 * voxel, limits, what);
  const auto& lo = dist.boxLow();
  const auto& bd = dist.boxDims();
  std::vector<float> sd = dist.boxValues();
  const size_t m = sd.size();
  limits.checkMemory(what + ": smoothing its surface", double(m) * 17.0 + double(n) * 4.0, "a smaller label map or smooth");
  std::vector<uint8_t> inside(m);
  for (size_t k = 0; k < bd[2]; ++k)
    for (size_t j = 0; j < bd[1]; ++j)
      for (size_t i = 0; i < bd[0]; ++i)
        inside[i + bd[0] * (j + bd[1] * k)] = inSet((lo[0] + i) + d.dims[0] * ((lo[1] + j) + d.dims[1] * (lo[2] + k)));
  if (smooth) {
    for (int pass = 0; pass < kLabelSmoothingPasses; ++pass) {
      const std::vector<float> g = gaussianBlurDense(sd.data(), bd, sigma, threads);
      const std::vector<float> gg = gaussianBlurDense(g.data(), bd, sigma, threads);
      for (size_t i = 0; i < m; ++i) {
        const float v = 2.0f * g[i] - gg[i];
        // Each voxel stays on its label's side of the surface.
        sd[i] = inside[i] ? std::min(v, 0.0f) : std::max(v, 0.0f);
      }
    }
  }
  for (size_t k = 0; k < bd[2]; ++k)
    for (size_t j = 0; j < bd[1]; ++j)
      for (size_t i = 0; i < bd[0]; ++i) {
        const double v = sd[i + bd[0] * (j + bd[1] * k)];
        out[(lo[0] + i) + d.dims[0] * ((lo[1] + j) + d.dims[1] * (lo[2] + k))] =
            float(std::clamp(0.5 - v / (2.0 * ramp), 0.0, 1.0));
      }
  return out;
}

}  // namespace vf
