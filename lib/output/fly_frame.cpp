#include "output/fly_frame.h"

#include <cmath>

#include "core/error.h"
#include "volume/volume.h"

namespace vf {

FieldUnit fieldUnit(const std::string& field) {
  if (field == "k1" || field == "k2" || field == "d1" || field == "d2") return FieldUnit::Direction;
  if (field == "kappa1" || field == "kappa2") return FieldUnit::InverseLength;
  if (field == "rho") return FieldUnit::Unitless;
  if (field == "link") return FieldUnit::FlyIndex;
  return FieldUnit::Unknown;
}

namespace {
Vec3d unit(const Vec3d& x) {
  const double len = x.length();
  return len > 0.0 ? x / len : Vec3d(0.0);
}
}  // namespace

FlyFrame::FlyFrame(const Volume& volume, Axes axes) : volume_(volume), axes_(axes), length_(volume.windowLength()) {
  const Vec3d o = position(Vec3f(0.0f));
  for (int i = 0; i < 3; ++i) {
    Vec3f e(0.0f);
    e[i] = 1.0f;
    a_[i] = position(e) - o;
  }
  // Columns of det(A)·A^-T: a1×a2, a2×a0, a0×a1.
  cof_[0] = a_[1].cross(a_[2]);
  cof_[1] = a_[2].cross(a_[0]);
  cof_[2] = a_[0].cross(a_[1]);
  det_ = a_[0].dot(cof_[0]);
  if (!(std::abs(det_) > 0.0)) internalError("the volume's window-to-world map is singular");
}

Vec3d FlyFrame::position(const Vec3f& w) const {
  return axes_ == Axes::World ? volume_.windowToWorld(Vec3d(w)) : volume_.windowToPatient(Vec3d(w));
}

Vec3d FlyFrame::direction(const Vec3f& t) const { return unit(a_[0] * t[0] + a_[1] * t[1] + a_[2] * t[2]); }

Vec3d FlyFrame::normal(const Vec3f& n) const { return unit((cof_[0] * n[0] + cof_[1] * n[1] + cof_[2] * n[2]) / det_); }

}  // namespace vf
