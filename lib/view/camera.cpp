#include "view/camera.h"

#include <algorithm>
#include <cmath>

namespace vf {

Camera::Camera(const CameraSettings& s, const Vec3d& extent, double w, double h,
               const openvdb::math::Mat3d& patient)
    : s_(s), width_(w), height_(h) {
  const double az = s.azimuthDeg * M_PI / 180.0, el = s.elevationDeg * M_PI / 180.0;
  target_ = extent * 0.5;
  Vec3d toEyeDir(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
  forward_ = -toEyeDir;
  Vec3d worldUp(0, 0, 1);
  if (std::abs(forward_.dot(worldUp)) > 0.999) worldUp = Vec3d(0, std::cos(az), 0) * (el > 0 ? 1 : -1);
  right_ = forward_.cross(worldUp);
  right_.normalize();
  up_ = right_.cross(forward_);
  if (s.rollDeg != 0.0) {
    const double roll = s.rollDeg * M_PI / 180.0;
    const Vec3d r = right_ * std::cos(roll) + up_ * std::sin(roll);
    up_ = up_ * std::cos(roll) - right_ * std::sin(roll);
    right_ = r;
  }
  // Frame the bounding sphere of the data so any rotation stays on the page.
  const double radius = 0.5 * extent.length();
  const double fit = 0.5 * std::min(w, h) * 0.95;
  if (s.perspective) {
    const double half = 0.5 * s.fovDeg * M_PI / 180.0;
    distance_ = s.distance > 0 ? s.distance : radius / std::sin(half);
    // At the target's depth the framing radius maps to `fit` points.
    scale_ = fit * s.zoom / (distance_ * std::tan(half));
  } else {
    distance_ = 4.0 * radius + 1.0;
    scale_ = fit * s.zoom / radius;
  }
  // The view was set up in the patient frame; bring it into window axes
  // (the rotation's inverse is its transpose).
  const openvdb::math::Mat3d back = patient.transpose();
  auto toWindow = [&](const Vec3d& v) { return back * v; };
  forward_ = toWindow(forward_);
  right_ = toWindow(right_);
  up_ = toWindow(up_);
  toEyeDir = toWindow(toEyeDir);
  eye_ = target_ + toEyeDir * distance_;
}

Camera::Projected Camera::project(const Vec3d& p) const {
  Vec3d d = p - eye_;
  double depth = d.dot(forward_);
  double x = d.dot(right_), y = d.dot(up_);
  if (s_.perspective) {
    if (depth <= 1e-9) return {0, 0, depth, false};
    double k = distance_ / depth;
    x *= k;
    y *= k;
  }
  return {0.5 * width_ + x * scale_, 0.5 * height_ - y * scale_, depth, depth > 0};
}

void Camera::reframe(double x, double y, double factor) {
  const Vec3d shift = right_ * ((x - 0.5 * width_) / scale_) - up_ * ((y - 0.5 * height_) / scale_);
  target_ += shift;
  eye_ += shift;
  if (factor > 0 && std::isfinite(factor)) scale_ *= factor;
}

Vec3d Camera::toEye(const Vec3d& p) const {
  if (!s_.perspective) return -forward_;
  Vec3d e = eye_ - p;
  e.normalize();
  return e;
}

}  // namespace vf
