// Moves shared by every behaviour that keeps flies on an iso-surface: the
// tangent-plane projection (thesis eq. 4.5) and the damped Newton
// reprojection onto F = D − iso = 0 (eq. 4.6, scaled down as the thesis found
// necessary against oscillation).
#pragma once
#include <algorithm>
#include <cmath>

#include <openvdb/math/Vec3.h>

#include "volume/volume.h"

namespace vf {

// (I − g⊗g/|g|²) v
inline Vec3d tangentPart(const Vec3d& v, const Vec3d& g) {
  const double gg = g.lengthSqr();
  return gg > 0.0 ? v - g * (v.dot(g) / gg) : v;
}

// Keeps a fly inside the data's window box: outside it, clamped sampling
// extends every surface that meets the border as a prism, and flies pushed
// along it would drift away from the data for ever.
inline Vec3d clampToWindow(const Vec3d& p, const Vec3d& extent) {
  return Vec3d(std::clamp(p[0], 0.0, extent[0]), std::clamp(p[1], 0.0, extent[1]), std::clamp(p[2], 0.0, extent[2]));
}

// `iterations` steps of p ← p − damping · F(p) g/|g|²; returns the gradient
// of the last iteration, whose −g/|g| is the fly's new normal (it was taken
// a fraction of a voxel from the final position, which is why each step's
// normal costs no extra samples). A move is limited to `maxMove` so a fly in
// a flat region cannot be thrown away.
inline Vec3d reproject(const Volume& vol, Vec3d& p, double iso, double damping, int iterations,
                       double maxMove) {
  Vec3d g(0.0);
  for (int k = 0; k < iterations; ++k) {
    // The volume's surface field (trilinear, or the Catmull–Rom tricubic
    // with interpolation = "cubic"): value and gradient at p in one pass.
    const double f = vol.surfaceSample(p, g) - iso;
    const double gg = g.lengthSqr();
    if (gg <= 0.0) break;
    Vec3d d = g * (damping * f / gg);
    const double len = d.length();
    if (len > maxMove) d *= maxMove / len;
    p = clampToWindow(p - d, vol.windowExtent());
  }
  return g;
}

// A tangent pair (t1, t2) at normal n that depends only on n: the random
// walk's C++ reference and its OpenCL kernel (kernels/random_walk.cl) build
// the same one, and the jitter of brute-force location uses it too.
inline void randomWalkTangents(const Vec3d& n, Vec3d& t1, Vec3d& t2) {
  const Vec3d a = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  t1 = n.cross(a);
  t1.normalize();
  t2 = n.cross(t1);
}

inline Vec3d normalFromGradient(const Vec3d& g, const Vec3d& fallback) {
  const double len = g.length();
  return len > 0.0 ? -g / len : fallback;
}

}  // namespace vf
