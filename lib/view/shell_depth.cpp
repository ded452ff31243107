#include "view/shell_depth.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace vf {

namespace {

constexpr size_t kMaxSide = 4096;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest float not above v: the grid may only understate a depth.
float floatBelow(double v) {
  float f = float(v);
  if (double(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

void ShellDepth::project(const Vec3d& p, double& x, double& y, double& z) const {
  const Vec3d d = p - eye_;
  x = d.dot(right_);
  y = d.dot(up_);
  z = d.dot(fwd_);
  if (perspective_) {
    x *= dist_ / z;
    y *= dist_ / z;
  }
}

ShellDepth::ShellDepth(const CellRanges::Shell& shell, const Volume& volume, const Camera& camera, int threads)
    : eye_(camera.eye()), right_(camera.right()), up_(camera.up()), fwd_(camera.forward()),
      perspective_(camera.perspective()), dist_((camera.eye() - camera.target()).length()) {
  const auto& n = volume.dims();
  if (!shell.complete || n[0] < 2 || n[1] < 2 || n[2] < 2) {
    bounded_ = false;
    return;
  }
  const Vec3d w = Vec3d(1.0) / volume.windowToIndex(Vec3d(1.0));  // a voxel step per axis, window units
  const Vec3d top(double(n[0] - 1) * w[0], double(n[1] - 1) * w[1], double(n[2] - 1) * w[2]);
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  for (int c = 0; c < 8; ++c) {
    const Vec3d p(c & 1 ? top[0] : 0.0, c & 2 ? top[1] : 0.0, c & 4 ? top[2] : 0.0);
    double x, y, z;
    project(p, x, y, z);
    // A box reaching behind a perspective eye has no bounded image.
    if (perspective_ && !(z > 1e-9 * dist_)) {
      bounded_ = false;
      return;
    }
    xlo = std::min(xlo, x);
    xhi = std::max(xhi, x);
    ylo = std::min(ylo, y);
    yhi = std::max(yhi, y);
  }
  // About a voxel per pixel: a cell covers two or three pixels a side.
  pixel_ = std::max(volume.meanVoxelInWindow(), std::max(xhi - xlo, yhi - ylo) / double(kMaxSide - 2));
  x0_ = xlo - pixel_;
  y0_ = ylo - pixel_;
  nx_ = size_t(std::ceil((xhi - x0_) / pixel_)) + 2;
  ny_ = size_t(std::ceil((yhi - y0_) / pixel_)) + 2;

  const int t = resolveThreads(threads);
  const size_t parts = size_t(std::max(1, t));
  std::vector<std::vector<float>> grids(parts);
  const size_t sy = n[0], sz = n[0] * n[1];
  // Orthographic: a cell's corners lie at fixed offsets from its lowest one.
  double dx[2] = {0, 0}, dy[2] = {0, 0}, dz = 0;
  for (int a = 0; a < 3; ++a) {
    const double rx = right_[a] * w[a], ry = up_[a] * w[a], rz = fwd_[a] * w[a];
    dx[0] += std::min(0.0, rx);
    dx[1] += std::max(0.0, rx);
    dy[0] += std::min(0.0, ry);
    dy[1] += std::max(0.0, ry);
    dz += std::min(0.0, rz);
  }
  // Rounding in the projection must only ever widen a footprint.
  const double widen = 1e-6 * pixel_, deepen = 1e-6 * volume.meanVoxelInWindow();
  parallelChunks(shell.cells.size(), t, parts, [&](size_t part, size_t b, size_t e) {
    std::vector<float>& grid = grids[part];
    grid.assign(nx_ * ny_, std::numeric_limits<float>::infinity());
    for (size_t c = b; c < e; ++c) {
      const size_t id = shell.cells[c];
      const Vec3d lowest(double(id % sy) * w[0], double(id / sy % n[1]) * w[1], double(id / sz) * w[2]);
      double xmin, xmax, ymin, ymax, zmin;
      if (!perspective_) {
        double x, y, z;
        project(lowest, x, y, z);
        xmin = x + dx[0];
        xmax = x + dx[1];
        ymin = y + dy[0];
        ymax = y + dy[1];
        zmin = z + dz;
      } else {
        xmin = ymin = zmin = kInf;
        xmax = ymax = -kInf;
        for (int k = 0; k < 8; ++k) {
          double x, y, z;
          project(lowest + Vec3d(k & 1 ? w[0] : 0.0, k & 2 ? w[1] : 0.0, k & 4 ? w[2] : 0.0), x, y, z);
          xmin = std::min(xmin, x);
          xmax = std::max(xmax, x);
          ymin = std::min(ymin, y);
          ymax = std::max(ymax, y);
          zmin = std::min(zmin, z);
        }
      }
      const float depth = floatBelow(zmin - deepen);
      const long px0 = std::max(0L, long(std::floor((xmin - widen - x0_) / pixel_)));
      const long px1 = std::min(long(nx_) - 1, long(std::floor((xmax + widen - x0_) / pixel_)));
      const long py0 = std::max(0L, long(std::floor((ymin - widen - y0_) / pixel_)));
      const long py1 = std::min(long(ny_) - 1, long(std::floor((ymax + widen - y0_) / pixel_)));
      for (long py = py0; py <= py1; ++py) {
        float* row = grid.data() + size_t(py) * nx_;
        for (long px = px0; px <= px1; ++px) row[px] = std::min(row[px], depth);
      }
    }
  });
  nearest_.assign(nx_ * ny_, std::numeric_limits<float>::infinity());
  for (const auto& grid : grids)
    for (size_t i = 0; i < grid.size(); ++i) nearest_[i] = std::min(nearest_[i], grid[i]);
}

double ShellDepth::reach(const Vec3d& s) const {
  if (!bounded_) return kInf;
  double x, y, z;
  project(s, x, y, z);
  if (perspective_ && !(z > 0.0)) return kInf;
  const double fx = std::floor((x - x0_) / pixel_), fy = std::floor((y - y0_) / pixel_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < double(nx_) && fy < double(ny_))) return kInf;
  const float nearest = nearest_[size_t(fy) * nx_ + size_t(fx)];
  if (nearest == std::numeric_limits<float>::infinity()) return -kInf;
  // The ray's depth falls from z to 0 at the eye: linearly in the distance
  // walked, at unit rate when orthographic, z / |eye − s| under perspective.
  const double ahead = z - double(nearest);
  return perspective_ ? ahead * ((eye_ - s).length() / z) : ahead;
}

}  // namespace vf
