#include "view/shell_depth.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace vf {

namespace {

constexpr size_t kMaxSide = 4096;
constexpr double kPixelsPerVoxel = 3.0;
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
  // A third of a voxel per pixel: a ray passing a shell cell by a pixel's
  // width still walks up to it, and at a voxel per pixel a third of the
  // flies facing the eye did so, twice as many as at a third.
  pixel_ = std::max(volume.meanVoxelInWindow() / kPixelsPerVoxel, std::max(xhi - xlo, yhi - ylo) / double(kMaxSide - 2));
  x0_ = xlo - pixel_;
  y0_ = ylo - pixel_;
  nx_ = size_t(std::ceil((xhi - x0_) / pixel_)) + 2;
  ny_ = size_t(std::ceil((yhi - y0_) / pixel_)) + 2;

  const int t = resolveThreads(threads);
  // The cells are listed about slice by slice, so each part's cells lie in
  // a slab of slices whose image is a window of the grid: the parts' own
  // grids cover only their windows, and the first part writes into the grid
  // itself.
  const size_t parts = std::max<size_t>(1, std::min(size_t(t), shell.cells.size()));
  // A complete shell names its cells in 32 bits: 32-bit divisions take
  // them apart at a fraction of the 64-bit ones' cost.
  const uint32_t sy = uint32_t(n[0]), ny = uint32_t(n[1]), sz = uint32_t(n[0] * n[1]);
  // Rounding in the projection must only ever widen a footprint.
  const double widen = 1e-6 * pixel_, deepen = 1e-6 * volume.meanVoxelInWindow();
  struct Window {
    long x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // pixels, inclusive
    std::vector<float> depth;
    float* row(long py) { return depth.data() + size_t(py - y0) * size_t(x1 - x0 + 1); }  // from x0
  };
  std::vector<Window> windows(parts);
  auto pixelRange = [&](double lo, double hi, double origin, size_t count, long& p0, long& p1) {
    p0 = std::max(0L, long(std::floor((lo - widen - origin) / pixel_)));
    p1 = std::min(long(count) - 1, long(std::floor((hi + widen - origin) / pixel_)));
  };
  nearest_.assign(nx_ * ny_, std::numeric_limits<float>::infinity());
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
  parallelChunks(shell.cells.size(), t, parts, [&](size_t part, size_t b, size_t e) {
    Window& win = windows[part];
    if (part == 0) {
      win.x1 = long(nx_) - 1;
      win.y1 = long(ny_) - 1;
    } else {
      // The slab of slices this part's cells lie in: the slice grows with
      // the id, whatever order the list keeps.
      const auto [first, last] = std::minmax_element(shell.cells.begin() + long(b), shell.cells.begin() + long(e));
      const double z0 = double(*first / sz) * w[2], z1 = double(*last / sz + 1) * w[2];
      double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
      for (int c = 0; c < 8; ++c) {
        double x, y, z;
        project(Vec3d(c & 1 ? top[0] : 0.0, c & 2 ? top[1] : 0.0, c & 4 ? z1 : z0), x, y, z);
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
      // A pixel of room each way for the projection's rounding.
      pixelRange(xmin - pixel_, xmax + pixel_, x0_, nx_, win.x0, win.x1);
      pixelRange(ymin - pixel_, ymax + pixel_, y0_, ny_, win.y0, win.y1);
      win.depth.assign(size_t(win.x1 - win.x0 + 1) * size_t(win.y1 - win.y0 + 1), std::numeric_limits<float>::infinity());
    }
    for (size_t c = b; c < e; ++c) {
      const uint32_t id = shell.cells[c];
      const Vec3d lowest(double(id % sy) * w[0], double(id / sy % ny) * w[1], double(id / sz) * w[2]);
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
      long px0, px1, py0, py1;
      pixelRange(xmin, xmax, x0_, nx_, px0, px1);
      pixelRange(ymin, ymax, y0_, ny_, py0, py1);
      px0 = std::max(px0, win.x0);
      px1 = std::min(px1, win.x1);
      py0 = std::max(py0, win.y0);
      py1 = std::min(py1, win.y1);
      for (long py = py0; py <= py1; ++py) {
        float* row = part == 0 ? nearest_.data() + size_t(py) * nx_ : win.row(py);
        for (long px = px0 - win.x0; px <= px1 - win.x0; ++px) row[px] = std::min(row[px], depth);
      }
    }
  });
  for (size_t part = 1; part < parts; ++part) {
    Window& win = windows[part];
    for (long py = win.y0; py <= win.y1; ++py) {
      const float* from = win.row(py);
      float* to = nearest_.data() + size_t(py) * nx_ + win.x0;
      for (long px = 0; px <= win.x1 - win.x0; ++px) to[px] = std::min(to[px], from[px]);
    }
  }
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
