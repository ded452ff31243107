// Trilinear interpolation in an x-fastest dense array: the one formula the
// volume, resampling and label distances share, so they agree to the bit.
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>

namespace vf {

// At continuous index (x, y, z), clamped to the grid first.
inline double trilinearAt(const float* data, const std::array<size_t, 3>& dims, double x, double y, double z) {
  x = std::clamp(x, 0.0, double(dims[0] - 1));
  y = std::clamp(y, 0.0, double(dims[1] - 1));
  z = std::clamp(z, 0.0, double(dims[2] - 1));
  const size_t i = std::min(size_t(x), dims[0] > 1 ? dims[0] - 2 : 0);
  const size_t j = std::min(size_t(y), dims[1] > 1 ? dims[1] - 2 : 0);
  const size_t k = std::min(size_t(z), dims[2] > 1 ? dims[2] - 2 : 0);
  const double fx = x - double(i), fy = y - double(j), fz = z - double(k);
  const size_t sx = dims[0] > 1 ? 1 : 0;
  const size_t sy = dims[1] > 1 ? dims[0] : 0;
  const size_t sz = dims[2] > 1 ? dims[0] * dims[1] : 0;
  const float* p = data + i + dims[0] * (j + dims[1] * k);
  const double c00 = p[0] + fx * (p[sx] - p[0]);
  const double c10 = p[sy] + fx * (p[sy + sx] - p[sy]);
  const double c01 = p[sz] + fx * (p[sz + sx] - p[sz]);
  const double c11 = p[sz + sy] + fx * (p[sz + sy + sx] - p[sz + sy]);
  const double c0 = c00 + fy * (c10 - c00);
  const double c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

}  // namespace vf
