// The vector and matrix types every stage shares: OpenVDB's math types under
// short names, so no module writes its own vectors or aliases them again.
// Vec3f is single precision (positions and normals stored per fly), Vec3d
// double (sampling, cameras, the C++ reference paths).
#pragma once
#include <openvdb/math/Mat3.h>
#include <openvdb/math/Vec3.h>

namespace vf {

using Vec3f = openvdb::math::Vec3s;
using Vec3d = openvdb::math::Vec3d;
using Mat3d = openvdb::math::Mat3d;

}  // namespace vf
