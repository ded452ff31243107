#include "volume/resample.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/parallel.h"
#include "volume/trilinear.h"
#include "volume/volume.h"

namespace vf {

namespace {

struct Lattice {
  std::array<size_t, 3> dims;
  Vec3d spacing, origin;
  openvdb::math::Mat3d direction;  // columns: index axes in the file's world frame
  std::string space;
};

Lattice latticeOf(const VoxelData& d) { return {d.dims, d.spacing, d.origin, d.direction, d.space}; }
Lattice latticeOf(const Volume& v) { return {v.dims(), v.spacing(), v.origin(), v.direction(), v.space()}; }

Vec3d toPatient(const Lattice& l, const Vec3d& ijk) {
  const Vec3d scaled(ijk[0] * l.spacing[0], ijk[1] * l.spacing[1], ijk[2] * l.spacing[2]);
  return spaceToLps(l.space) * (l.origin + l.direction * scaled);
}

Vec3d toVoxel(const Lattice& l, const Vec3d& lps) {
  const Vec3d rel = spaceToLps(l.space) * lps - l.origin;
  const Vec3d scaled = l.direction.inverse() * rel;
  return Vec3d(scaled[0] / l.spacing[0], scaled[1] / l.spacing[1], scaled[2] / l.spacing[2]);
}

PatientBox boxOf(const Lattice& l) {
  PatientBox b{Vec3d(1e300), Vec3d(-1e300)};
  for (int c = 0; c < 8; ++c) {
    const Vec3d ijk(c & 1 ? double(l.dims[0] - 1) : 0.0, c & 2 ? double(l.dims[1] - 1) : 0.0,
                    c & 4 ? double(l.dims[2] - 1) : 0.0);
    const Vec3d p = toPatient(l, ijk);
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], p[a]);
      b.hi[a] = std::max(b.hi[a], p[a]);
    }
  }
  return b;
}

}  // namespace

Vec3d voxelToPatient(const VoxelData& data, const Vec3d& ijk) { return toPatient(latticeOf(data), ijk); }
Vec3d patientToVoxel(const VoxelData& data, const Vec3d& lps) { return toVoxel(latticeOf(data), lps); }

bool PatientBox::overlaps(const PatientBox& o) const {
  for (int a = 0; a < 3; ++a)
    if (hi[a] < o.lo[a] || o.hi[a] < lo[a]) return false;
  return true;
}

std::string PatientBox::describe() const {
  std::ostringstream s;
  s.precision(4);
  s << "x " << lo[0] << ".." << hi[0] << ", y " << lo[1] << ".." << hi[1] << ", z " << lo[2] << ".." << hi[2]
    << " mm (LPS)";
  return s.str();
}

PatientBox patientBox(const VoxelData& data) { return boxOf(latticeOf(data)); }
PatientBox patientBox(const Volume& v) { return boxOf(latticeOf(v)); }

bool sameLattice(const VoxelData& data, const Volume& frame) {
  const Lattice a = latticeOf(data), b = latticeOf(frame);
  if (a.dims != b.dims) return false;
  const double voxel = std::min({b.spacing[0], b.spacing[1], b.spacing[2]});
  // Every corner of the grid in the same patient place, within 1/100 voxel.
  for (int c = 0; c < 8; ++c) {
    const Vec3d ijk(c & 1 ? double(a.dims[0] - 1) : 0.0, c & 2 ? double(a.dims[1] - 1) : 0.0,
                    c & 4 ? double(a.dims[2] - 1) : 0.0);
    if ((toPatient(a, ijk) - toPatient(b, ijk)).length() > 0.01 * voxel) return false;
  }
  return true;
}

VoxelData resampleOnto(const VoxelData& data, const Volume& frame, Interpolation how, float outside,
                       const ResourceLimits& limits, const std::string& what, int threads) {
  const Lattice src = latticeOf(data), dst = latticeOf(frame);
  const size_t n = dst.dims[0] * dst.dims[1] * dst.dims[2];
  limits.checkMemory(what + ": resampling onto the first volume's grid", double(n) * 4.0,
                     "a smaller first volume, or volumes on one grid");
  VoxelData out;
  out.dims = dst.dims;
  out.spacing = dst.spacing;
  out.origin = dst.origin;
  out.direction = dst.direction;
  out.space = dst.space;
  out.type = data.type;
  out.formatRange = data.formatRange;
  out.source = data.source;
  out.values.assign(n, outside);
  // Frame voxel → source voxel is affine: take its columns once.
  const Vec3d base = toVoxel(src, toPatient(dst, Vec3d(0.0)));
  Vec3d axis[3];
  for (int a = 0; a < 3; ++a) {
    Vec3d e(0.0);
    e[a] = 1.0;
    axis[a] = toVoxel(src, toPatient(dst, e)) - base;
  }
  const size_t nx = src.dims[0], ny = src.dims[1], nz = src.dims[2];
  const double tol = 1e-6;  // a frame voxel on the source's last plane is inside
  auto sample = [&](const Vec3d& q) -> float {
    for (int a = 0; a < 3; ++a)
      if (q[a] < -tol || q[a] > double(src.dims[a] - 1) + tol) return outside;
    if (how == Interpolation::Nearest) {
      const size_t i = size_t(std::lround(std::clamp(q[0], 0.0, double(nx - 1))));
      const size_t j = size_t(std::lround(std::clamp(q[1], 0.0, double(ny - 1))));
      const size_t k = size_t(std::lround(std::clamp(q[2], 0.0, double(nz - 1))));
      return data.values[i + nx * (j + ny * k)];
    }
    return float(trilinearAt(data.values.data(), src.dims, q[0], q[1], q[2]));
  };
  parallelFor(dst.dims[2], resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k)
      for (size_t j = 0; j < dst.dims[1]; ++j) {
        const Vec3d row = base + axis[1] * double(j) + axis[2] * double(k);
        float* o = out.values.data() + dst.dims[0] * (j + dst.dims[1] * k);
        for (size_t i = 0; i < dst.dims[0]; ++i) o[i] = sample(row + axis[0] * double(i));
      }
  });
  return out;
}

}  // namespace vf
