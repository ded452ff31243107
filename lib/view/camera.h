// The view: an orbit camera around the centre of the data's window, with
// azimuth about the superior (z) axis, elevation above the axial plane, zoom,
// and an orthographic or perspective projection onto a page of width × height
// points. Azimuth 0, elevation 0 looks at the anterior face (from −y) with
// +z (superior) up, in the LPS patient frame.
#pragma once
#include <string>

#include "core/geometry.h"

namespace vf {

struct CameraSettings {
  bool perspective = false;
  double azimuthDeg = 0.0, elevationDeg = 0.0, zoom = 1.0;
  double rollDeg = 0.0;  // turns the picture about the view axis, counter-clockwise
  double fovDeg = 30.0;  // perspective only
  // Eye distance from the window centre in window units; 0 frames the
  // data's bounding sphere. Perspective only: an orthographic eye sits far
  // outside the data whatever this says.
  double distance = 0.0;
};

class Camera {
 public:
  // `extent` is the data's window extent (the box the camera frames);
  // `patient` rotates window axes into the patient frame the view angles
  // are given in (Volume::patientRotation), about the box's centre.
  Camera(const CameraSettings& s, const Vec3d& extent, double pageWidth, double pageHeight,
         const openvdb::math::Mat3d& patient = openvdb::math::Mat3d::identity());

  // Page coordinates (points, x right, y down) and depth along the view
  // direction (larger = farther).
  struct Projected { double x, y, depth; bool inFront; };
  Projected project(const Vec3d& p) const;
  // Unit vector from p towards the eye (thesis ~e_i).
  Vec3d toEye(const Vec3d& p) const;
  // Page points per window unit at the target's depth.
  double scale() const { return scale_; }
  const Vec3d& forward() const { return forward_; }
  const Vec3d& right() const { return right_; }
  const Vec3d& up() const { return up_; }
  const Vec3d& eye() const { return eye_; }
  const Vec3d& target() const { return target_; }
  bool perspective() const { return s_.perspective; }
  const CameraSettings& settings() const { return s_; }
  double pageWidth() const { return width_; }
  double pageHeight() const { return height_; }
  // Brings page point (x, y) to the page's centre and scales the picture
  // about it by `factor` (a lateral move of eye and target, then a zoom).
  void reframe(double x, double y, double factor);

 private:
  CameraSettings s_;
  Vec3d target_, eye_, forward_, right_, up_;
  double width_, height_, scale_, distance_;
};

}  // namespace vf
