#include "view/clear_depth.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vf {

ClearDepth::ClearDepth(const Volume& volume, const CellRanges& ranges, const std::vector<double>& iso,
                       const Camera& cam)
    : cam_(&cam) {
  if (iso.empty()) return;
  lowest_ = *std::min_element(iso.begin(), iso.end());
  const double longer = std::max(cam.pageWidth(), cam.pageHeight());
  tile_ = longer / kTiles;
  nx_ = std::max(1, int(std::ceil(cam.pageWidth() / tile_)));
  ny_ = std::max(1, int(std::ceil(cam.pageHeight() / tile_)));
  nearest_.assign(size_t(nx_) * size_t(ny_), std::numeric_limits<float>::infinity());
  margin_ = volume.meanVoxelInWindow();
  const auto& nb = ranges.blocks();
  const auto& dims = volume.dims();
  const Vec3d voxel = volume.voxelInWindow();
  const size_t B = CellRanges::kBlock;
  // The blocks' ranges are over float samples; the walk compares doubles.
  // A block whose top is within a float's rounding of the lowest iso-value
  // counts as reaching it.
  const double level = lowest_ - 1e-6 * std::max(1.0, std::abs(lowest_));
  for (size_t k = 0; k < nb[2]; ++k)
    for (size_t j = 0; j < nb[1]; ++j)
      for (size_t i = 0; i < nb[0]; ++i) {
        if (double(ranges.hi(i, j, k)) < level) continue;
        const size_t lo[3] = {i * B, j * B, k * B};
        const size_t hi[3] = {std::min((i + 1) * B, dims[0] - 1), std::min((j + 1) * B, dims[1] - 1),
                              std::min((k + 1) * B, dims[2] - 1)};
        double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0, d0 = x0;
        for (int c = 0; c < 8; ++c) {
          const Vec3d corner(double(c & 1 ? hi[0] : lo[0]) * voxel[0], double(c & 2 ? hi[1] : lo[1]) * voxel[1],
                             double(c & 4 ? hi[2] : lo[2]) * voxel[2]);
          const Camera::Projected q = cam.project(corner);
          // The box of the projected corners holds the block's projection
          // only while every corner is in front of the eye.
          if (!q.inFront || !std::isfinite(q.x) || !std::isfinite(q.y)) {
            nearest_.clear();
            return;
          }
          x0 = std::min(x0, q.x);
          x1 = std::max(x1, q.x);
          y0 = std::min(y0, q.y);
          y1 = std::max(y1, q.y);
          d0 = std::min(d0, q.depth);
        }
        // A tile of slack each way: rounding at tile edges never drops a block.
        const int tx0 = std::max(0, int(std::floor(x0 / tile_)) - 1), tx1 = std::min(nx_ - 1, int(std::floor(x1 / tile_)) + 1);
        const int ty0 = std::max(0, int(std::floor(y0 / tile_)) - 1), ty1 = std::min(ny_ - 1, int(std::floor(y1 / tile_)) + 1);
        // Nearer by a voxel's margin, rounded down to float.
        const float d = std::nextafter(float(d0 - margin_), -std::numeric_limits<float>::infinity());
        for (int ty = ty0; ty <= ty1; ++ty)
          for (int tx = tx0; tx <= tx1; ++tx) {
            float& t = nearest_[size_t(ty) * size_t(nx_) + size_t(tx)];
            t = std::min(t, d);
          }
      }
  valid_ = true;
}

double ClearDepth::reach(const Vec3d& s) const {
  const double none = std::numeric_limits<double>::infinity();
  if (!valid_) return none;
  const Camera::Projected q = cam_->project(s);
  if (!q.inFront || !(q.x >= 0.0) || !(q.y >= 0.0)) return none;
  const int tx = int(q.x / tile_), ty = int(q.y / tile_);
  if (tx >= nx_ || ty >= ny_) return none;
  const double nearest = double(nearest_[size_t(ty) * size_t(nx_) + size_t(tx)]);
  if (!std::isfinite(nearest)) return none;
  // Depth falls along the ray towards the eye at the rate e·(−forward).
  const double rate = -cam_->toEye(s).dot(cam_->forward());
  if (!(rate > 1e-9)) return none;
  return std::max(0.0, (q.depth - nearest) / rate) + margin_;
}

}  // namespace vf
