// Generated volumes for the anatomy tests (several volumes, label maps,
// regions, clips): analytic fields and label maps written as NRRD files on
// any grid, so the scene tests read them as a user's files are read.
#pragma once
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "test_support.h"

namespace vf::test {

struct TestGrid {
  std::array<size_t, 3> dims{32, 32, 32};
  Vec3d spacing{1.0, 1.0, 1.0};
  Vec3d origin{0.0, 0.0, 0.0};
  openvdb::math::Mat3d direction = openvdb::math::Mat3d::identity();  // columns: index axes in LPS

  Vec3d patient(size_t i, size_t j, size_t k) const {
    return origin + direction * Vec3d(double(i) * spacing[0], double(j) * spacing[1], double(k) * spacing[2]);
  }
  // A grid of `dims` and `spacing` centred on `centre`, its axes `direction`.
  static TestGrid centredOn(const Vec3d& centre, std::array<size_t, 3> dims, const Vec3d& spacing,
                            const openvdb::math::Mat3d& direction) {
    TestGrid g{dims, spacing, Vec3d(0.0), direction};
    const Vec3d half(0.5 * double(dims[0] - 1) * spacing[0], 0.5 * double(dims[1] - 1) * spacing[1],
                     0.5 * double(dims[2] - 1) * spacing[2]);
    g.origin = centre - direction * half;
    return g;
  }
};

// An NRRD file (LPS, raw attached data) with f(patient point) at every voxel,
// stored as `type` ("float", "uint8" or "short").
inline void writeNrrd(const std::string& path, const TestGrid& g, const std::string& type,
                      const std::function<double(const Vec3d&)>& f) {
  std::ostringstream h;
  h.precision(17);
  h << "NRRD0004\ntype: " << type << "\ndimension: 3\nspace: left-posterior-superior\nsizes: " << g.dims[0] << " "
    << g.dims[1] << " " << g.dims[2] << "\nspace directions:";
  for (int a = 0; a < 3; ++a)
    h << " (" << g.direction[0][a] * g.spacing[a] << "," << g.direction[1][a] * g.spacing[a] << ","
      << g.direction[2][a] * g.spacing[a] << ")";
  h << "\nspace origin: (" << g.origin[0] << "," << g.origin[1] << "," << g.origin[2] << ")\nencoding: raw\nendian: little\n\n";
  std::vector<double> v;
  for (size_t k = 0; k < g.dims[2]; ++k)
    for (size_t j = 0; j < g.dims[1]; ++j)
      for (size_t i = 0; i < g.dims[0]; ++i) v.push_back(f(g.patient(i, j, k)));
  writeText(path, h.str());
  const auto bytes = type == "uint8"   ? encodeSamples<uint8_t>(v, false)
                     : type == "short" ? encodeSamples<int16_t>(v, false)
                                       : encodeSamples<float>(v, false);
  appendBytes(path, bytes.data(), bytes.size());
}

// The analytic sphere field of the phantoms (phantom.h): 255 at the centre
// side, 0 outside, a ramp `ramp` mm wide whose 127.5 level is the sphere.
inline double sphereField(const Vec3d& p, const Vec3d& c, double r, double ramp = 4.0) {
  const double d = (p - c).length() - r;
  return 255.0 * std::clamp(0.5 - d / ramp, 0.0, 1.0);
}

inline openvdb::math::Mat3d rotation(double zDeg, double xDeg) {
  const double a = zDeg * M_PI / 180, b = xDeg * M_PI / 180;
  openvdb::math::Mat3d rz(std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0);
  openvdb::math::Mat3d rx(1.0, 0.0, 0.0, 0.0, std::cos(b), -std::sin(b), 0.0, std::sin(b), std::cos(b));
  return rz * rx;
}

}  // namespace vf::test
