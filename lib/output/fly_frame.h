// A fly's quantities in the units of a frame outside the window: the volume
// file's world axes (the PLY writer) or the LPS patient frame in mm (the
// Python module's arrays). Both are affine images of the window, so
// positions and tangent directions go through the map A, normals through
// A^-T, and curvatures (1/window unit) divide by the window length.
#pragma once
#include <string>

#include "core/geometry.h"

namespace vf {

class Volume;

// What an optional swarm field (particles/swarm.h) is, for converting it.
enum class FieldUnit { Unknown, Direction, InverseLength, Unitless, FlyIndex };
FieldUnit fieldUnit(const std::string& field);

class FlyFrame {
 public:
  enum class Axes { World, Patient };
  // Throws Internal when the volume's map is singular (a loader let a
  // degenerate grid through).
  FlyFrame(const Volume& volume, Axes axes);

  Vec3d position(const Vec3f& w) const;
  Vec3d direction(const Vec3f& t) const;  // unit
  Vec3d normal(const Vec3f& n) const;     // unit
  double inverseLength(double k) const { return k / length_; }

 private:
  const Volume& volume_;
  Axes axes_;
  Vec3d a_[3], cof_[3];
  double det_ = 1.0, length_ = 1.0;
};

}  // namespace vf
