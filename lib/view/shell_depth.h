// How far a line of sight has to be walked, per view. A walk that starts
// off a surface can meet one only in a cell of the surfaces' shell
// (CellRanges::Shell); the shell's cells, projected for the view, give per
// pixel of a screen grid (a third of a voxel per pixel) the nearest depth
// any of them reaches over that pixel. A ray towards the eye stays over its
// own start's pixel, so past that depth it meets no surface: the walk to the
// eye (trilinear_ray.h) can stop there with the same answer. Visible flies,
// whose rays would otherwise run on through the air to the volume's edge,
// then walk only the few cells in front of their own surface.
//
// Cost per view: one projection per shell cell (about the cells a surface
// passes through) and a grid of the volume's projected size, three pixels
// per voxel (16 ms for 658 k shell cells on 2 cores).
#pragma once
#include <cstddef>
#include <vector>

#include "view/camera.h"
#include "view/cell_ranges.h"
#include "volume/volume.h"

namespace vf {

class ShellDepth {
 public:
  ShellDepth(const CellRanges::Shell& shell, const Volume& volume, const Camera& camera, int threads);

  // Along the ray from s towards the eye (window units), the distance past
  // which it meets no cell of the shell; +infinity when that is not known
  // (an incomplete shell, a cell reaching behind a perspective eye), and
  // possibly negative when no shell cell lies in front of s.
  double reach(const Vec3d& s) const;

 private:
  // Screen position (x right, y up; under perspective scaled by distance
  // over depth) and depth along the view direction of a window point.
  void project(const Vec3d& p, double& x, double& y, double& z) const;

  Vec3d eye_, right_, up_, fwd_;
  bool perspective_ = false, bounded_ = true;
  double dist_ = 1.0;
  double x0_ = 0, y0_ = 0, pixel_ = 1;  // the grid's corner and pixel size in screen units
  size_t nx_ = 0, ny_ = 0;
  std::vector<float> nearest_;  // per pixel, +inf where no shell cell reaches
};

}  // namespace vf
