// Smoothing the direction field (thesis 5.3.2): every fly carries a cross-
// field, an unordered pair of tangent directions {±d1, ±d2}, initialised from
// the principal curvature directions (k1, k2) and smoothed by a reliability-
// weighted average over the fly's immediate neighbours (eq. 5.14), each
// neighbour's directions first rotated into the fly's tangent plane by the
// rotation taking its normal to the fly's (eqs. 5.12, 5.13, done with dot and
// cross products only).
//
// Only d1 is smoothed; d2 = n × d1. For an orthogonal pair this is exactly
// eq. 5.14 applied to d2 as well (see docs/smoothing.md): the candidates
// {±d'_j1, ±d'_j2} are closed under the quarter turn v ↦ n × v, so the
// candidate closest to n × d1 is n × (the one closest to d1) and the sum for
// d2 is n × the sum for d1. Smoothing both separately would cost twice as much
// and only let rounding drift them apart.
//
// One step is Jacobi style: every fly's new d1 reads only the previous field,
// so the result does not depend on evaluation order or thread count.
// smoothFieldStepReference is the plain C++ definition (double precision,
// the literal 3-D rotation per pair and step); SmoothFieldDevice
// (smooth_field_cl.cpp) runs kernels/smooth_field.cl, which applies the same
// rotations precomputed once in tangent frames, and must agree with it to
// float precision.
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "particles/cell_grid.h"

namespace vf {

class ComputeDevice;

struct SmoothFieldSettings {
  double radius = 0.0;  // neighbourhood N(p_i): flies closer than this (window units)
};

struct SmoothFieldStepResult {
  // The field disagreement before the step: the mean angle (degrees) between
  // a fly's d1 and the best-matching candidate ±d'_j1, ±d'_j2 of each
  // neighbour, weighted by the neighbour's ρ_j (the weight eq. 5.14 gives it).
  double smoothness = 0.0;
  double weight = 0.0;  // Σ ρ_j over all (fly, neighbour) pairs; 0 = no reliable pair
  size_t pairs = 0;     // (fly, neighbour) pairs that took part
};

// ---- Shared maths (the kernel's twins are in kernels/smooth_field.cl) ----
// In their own namespace: surface/curvature has its own vf::fieldReliability
// (the same eq. 5.11).
namespace crossfield {

// Eqs. 5.12–5.13: rotates d (tangent at p_j) by the rotation about
// a = n_i × n_j / |n_i × n_j| that takes n_j to n_i. With w = n_i × n_j
// (|w| = sin α) and c = n_i · n_j (= cos α) Rodrigues' formula needs no
// trigonometry: d' = c d + d × w + w (d · w) / (1 + c). Defined for c > -1;
// callers skip neighbours whose normal faces away (c ≤ 0).
inline Vec3d rotateIntoPlane(const Vec3d& d, const Vec3d& nj, const Vec3d& ni) {
  const Vec3d w = ni.cross(nj);
  const double c = ni.dot(nj);
  return d * c + d.cross(w) + w * (d.dot(w) / (1.0 + c));
}

// Of the four candidates ±a, ±(n × a) (a rotated neighbour's cross-field,
// a ⟂ n), the one closest to d; *cosine gets its dot product with d
// (≥ max(|d·a|, |d·(n×a)|)). Ties pick ±a.
inline Vec3d closestOfCross(const Vec3d& d, const Vec3d& a, const Vec3d& n, double* cosine) {
  const Vec3d b = n.cross(a);
  const double pa = d.dot(a), pb = d.dot(b);
  if (std::abs(pa) >= std::abs(pb)) {
    *cosine = std::abs(pa);
    return pa >= 0.0 ? a : -a;
  }
  *cosine = std::abs(pb);
  return pb >= 0.0 ? b : -b;
}

// acos(x) for x in [0, 1] by Abramowitz & Stegun 4.4.46 (|error| ≤ 2e-8
// rad): only the smoothness figure uses it, and the same polynomial in the
// kernel keeps the two figures alike. Values outside [0, 1] are clamped.
inline double acosUnit(double x) {
  x = std::min(1.0, std::max(0.0, x));
  const double p = 1.5707963050 + x * (-0.2145988016 + x * (0.0889789874 + x * (-0.0501743046 +
                   x * (0.0308918810 + x * (-0.0170881256 + x * (0.0066700901 + x * (-0.0012624911)))))));
  return std::sqrt(1.0 - x) * p;
}

// A fixed unit tangent at n (the tangent part of the coordinate axis least
// aligned with n): the fallback direction, and e1 of the kernel's frames.
Vec3d fixedTangent(const Vec3d& n);

// Eqs. 5.10–5.11: the field reliability from the principal curvatures
// (order does not matter): 0 where both |κ| < ε (flat: no principal
// direction), else 1 − |2(|s| − ½)| with the shape index
// s = (2/π) atan((κ1 + κ2)/(κ1 − κ2)), κ1 ≥ κ2. 1 on cylinders, 0 on spheres
// and saddles with κ1 = −κ2. Used when SmoothField is given its own ε;
// normally ρ comes from the Curvature behaviour.
double fieldReliability(double kappa1, double kappa2, double epsilon);

// The initial d1 of a fly (thesis: d1 = k1, d2 = k2): k1 projected into the
// tangent plane of n and normalised; if that vanishes, the quarter turn of
// k2's projection; if both vanish (unfilled or normal-aligned directions),
// a fixed tangent from the coordinate axis least aligned with n.
Vec3d initialDirection(const Vec3d& k1, const Vec3d& k2, const Vec3d& n);

// Unit d projected into the tangent plane of n, or `fallback` when the
// projection is (nearly) zero.
inline Vec3d tangentUnit(const Vec3d& d, const Vec3d& n, const Vec3d& fallback) {
  const Vec3d t = d - n * n.dot(d);
  const double l2 = t.lengthSqr();
  return l2 > 1e-24 ? t / std::sqrt(l2) : fallback;
}

}  // namespace crossfield

// ---- One step ----

// Reads d1 and writes newD1 (resized; may not alias d1). position, normal
// and rho are per fly; grid is built over `position` with cell ≥ radius. With
// update false only the figure is computed (newD1 untouched).
SmoothFieldStepResult smoothFieldStepReference(const SmoothFieldSettings& s, const CellGrid& grid,
                                               const std::vector<Vec3f>& position,
                                               const std::vector<Vec3f>& normal, const std::vector<float>& rho,
                                               const std::vector<Vec3f>& d1, std::vector<Vec3f>& newD1,
                                               int threads, bool update = true);

// d2 = n × d1 for every fly.
void crossFieldSecond(const std::vector<Vec3f>& normal, const std::vector<Vec3f>& d1, std::vector<Vec3f>& d2,
                      int threads);

// The OpenCL path. The flies do not move while the field is smoothed, so the
// neighbour lists and each pair's rotation (eqs. 5.12–5.13, as a 2×2 rotation
// between the flies' fixed tangent frames) are built once here and uploaded;
// the field stays on the device between steps, double-buffered, and each
// step reads it back in fly order. `position` is what `grid` was built from.
class SmoothFieldDevice {
 public:
  SmoothFieldDevice(ComputeDevice& dev, const SmoothFieldSettings& s, const CellGrid& grid,
                    const std::vector<Vec3f>& position, const std::vector<Vec3f>& normal,
                    const std::vector<float>& rho, int threads);
  ~SmoothFieldDevice();
  SmoothFieldDevice(const SmoothFieldDevice&) = delete;
  SmoothFieldDevice& operator=(const SmoothFieldDevice&) = delete;

  // Uploads the field (fly order) the next step starts from.
  void setField(const std::vector<Vec3f>& d1);
  // One step from the device's field; writes the new field to newD1 and,
  // when given, d2 = n × d1 to newD2 (fly order). With update false only the
  // figure of the current field.
  SmoothFieldStepResult step(std::vector<Vec3f>& newD1, std::vector<Vec3f>* newD2 = nullptr, bool update = true);
  size_t pairs() const;  // (fly, neighbour) pairs in the lists

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vf
