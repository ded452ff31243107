#include "volume/scan_smoothing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/text.h"
#include "volume/blurred_volume.h"

namespace vf {

std::array<double, 3> smoothingSigmaVoxels(const openvdb::math::Vec3d& spacing, double sigmaMm) {
  std::array<double, 3> s{};
  for (int a = 0; a < 3; ++a) s[size_t(a)] = sigmaMm > 0.0 ? sigmaMm / spacing[a] : 0.0;
  return s;
}

double scanSmoothingBytes(size_t voxels) { return double(voxels) * 12.0; }

ScanSmoothing smoothScan(VoxelData& data, double sigmaMm, const ResourceLimits& limits, const std::string& where,
                         int threads) {
  if (!std::isfinite(sigmaMm) || sigmaMm < 0.0) {
    std::ostringstream o;
    o << where << ": 'smooth_mm' must be a finite Gaussian sigma >= 0 mm (0 = off), got " << sigmaMm;
    badInput(o.str());
  }
  ScanSmoothing out;
  if (sigmaMm == 0.0) return out;
  // Fix the normalisation to the raw scan's before the values change.
  finaliseRanges(data);
  out.sigmaVoxels = smoothingSigmaVoxels(data.spacing, sigmaMm);
  limits.resolved().checkMemory(where + ": smooth_mm = " + formatNumber(sigmaMm) + " (" +
                                    std::to_string(data.dims[0]) + "x" + std::to_string(data.dims[1]) + "x" +
                                    std::to_string(data.dims[2]) + " voxels)",
                                scanSmoothingBytes(data.voxelCount()), "smooth_mm = 0 needs none");
  const auto start = std::chrono::steady_clock::now();
  std::vector<float> smoothed = gaussianBlurDense(data.values.data(), data.dims, out.sigmaVoxels, threads);
  data.values = std::move(smoothed);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  data.source += " (smooth_mm " + formatNumber(sigmaMm) + ")";
  return out;
}

SmoothingSuggestion suggestScanSmoothing(const openvdb::math::Vec3d& spacing) {
  SmoothingSuggestion s;
  double lo = spacing[0], hi = spacing[0];
  s.sliceAxis = 0;
  for (int a = 1; a < 3; ++a) {
    lo = std::min(lo, spacing[a]);
    if (spacing[a] > hi) {
      hi = spacing[a];
      s.sliceAxis = a;
    }
  }
  if (!(lo > 0.0) || !std::isfinite(hi)) return s;
  s.anisotropy = hi / lo;
  if (s.anisotropy > kAnisotropyForSmoothing) {
    // The slice spacing, to a tenth of a mm.
    s.smoothMm = std::round(hi * 10.0) / 10.0;
    if (s.smoothMm <= 0.0) s.smoothMm = hi;
  }
  return s;
}

std::string describeSmoothingSuggestion(const SmoothingSuggestion& s, const openvdb::math::Vec3d& spacing) {
  if (!(s.smoothMm > 0.0)) return "";
  const int a = s.sliceAxis;
  double finest = std::min({spacing[0], spacing[1], spacing[2]});
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "smoothing: anisotropic voxels (%g along axis %d, %g across: %.2gx): suggest smooth_mm = %g in the "
                "[volume] table, a Gaussian sigma of one slice spacing that smooths the slice staircase away "
                "(docs/scan-smoothing.md)",
                spacing[a], a, finest, s.anisotropy, s.smoothMm);
  return buf;
}

}  // namespace vf
