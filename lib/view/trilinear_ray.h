// The trilinear iso-surfaces of a volume, walked exactly along rays: the
// near field of the visibility truth (ray_truth.h) and the visibility
// stage's near-field check (visibility.h) share this one walk, so the stage
// and the truth it is measured against agree on what a thin sheet or a
// speck is.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "view/camera.h"
#include "view/cell_ranges.h"
#include "volume/volume.h"

namespace vf {

class FlyDomain;

// The trilinear field of Volume::valueIndex in double precision, walked
// along rays cell by cell. Along a ray the interpolant in one cell is a
// cubic in the ray parameter, so its range over the cell, and where it first
// crosses a value, are found exactly (to rounding), not by sampling. With
// `ranges` (the volume's own), blocks of cells no surface of the walk
// crosses are stepped over whole: the same answers, at a cost that follows
// the surfaces a ray passes rather than its length.
class TrilinearField {
 public:
  TrilinearField(const Volume& v, const std::vector<double>& iso, const CellRanges* ranges = nullptr)
      : data_(v.dense().data()), iso_(iso), ipw_(v.windowToIndex(Vec3d(1.0))), ranges_(ranges) {
    for (int a = 0; a < 3; ++a) {
      n_[a] = v.dims()[a];
      walkable_ = walkable_ && n_[a] >= 2;
    }
    stride_[0] = 1;
    stride_[1] = n_[0];
    stride_[2] = n_[0] * n_[1];
    if (ranges_ && !iso_.empty()) {
      const double level = *std::min_element(iso_.begin(), iso_.end());
      if (std::isfinite(level)) below_ = ranges_->below(v, level);
    }
  }
  // False when an axis has a single voxel: no cells to walk.
  bool walkable() const { return walkable_; }

  // Where the ray s + t e (t >= 0) leaves the data's box: 0 when it never
  // meets it.
  double exitDistance(const Vec3d& s, const Vec3d& e) const {
    double o[3], d[3], tlo, thi;
    return boxSpan(s, e, std::numeric_limits<double>::infinity(), o, d, tlo, thi) ? thi : 0.0;
  }

  // Value at window point w, clamped to the box like Volume::value.
  double at(const Vec3d& w) const {
    double q[3];
    size_t c[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = std::clamp(w[a] * ipw_[a], 0.0, double(n_[a] - 1));
      c[a] = std::min(size_t(q[a]), n_[a] - 2);
      q[a] -= double(c[a]);
    }
    const float* p = data_ + c[0] + stride_[1] * c[1] + stride_[2] * c[2];
    const size_t sy = stride_[1], sz = stride_[2];
    const double c00 = p[0] + q[0] * (p[1] - p[0]);
    const double c10 = p[sy] + q[0] * (p[sy + 1] - p[sy]);
    const double c01 = p[sz] + q[0] * (p[sz + 1] - p[sz]);
    const double c11 = p[sz + sy] + q[0] * (p[sz + sy + 1] - p[sz + sy]);
    const double c0 = c00 + q[1] * (c10 - c00), c1 = c01 + q[1] * (c11 - c01);
    return c0 + q[2] * (c1 - c0);
  }

  // True when the ray s + t e (window units, e unit), t in [0, tEnd], meets
  // a surface: for iso-value `own` (-1: none), value >= iso somewhere at
  // t >= t0; for every other one, value - iso of another sign than where the
  // ray enters the box. Only the part inside the box counts. `scratch` holds
  // one byte per iso-value.
  bool hidden(const Vec3d& s, const Vec3d& e, double tEnd, int own, double t0, uint8_t* scratch) const {
    // Own material only counts where value >= its iso-value, whichever side
    // the walk starts on, so only the other iso-values' classes at the entry
    // matter, and bar the leaps: with no others there is nothing to read
    // there, and a surface point a rounding inside its own surface leaps.
    const bool others = hasOtherIso(own);
    bool entered = !others, hit = false, below = !others;
    auto enter = [&](double v0) {
      // Classes (value >= iso) the other iso-values start in.
      below = true;
      for (size_t k = 0; k < iso_.size(); ++k) {
        scratch[k] = v0 >= iso_[k];
        below = below && (int(k) == own || !scratch[k]);
      }
      entered = true;
    };
    // A block (or cell) whose corner range lies on the ray's entry side of
    // every other iso-value, and below its own one, holds no crossing.
    auto closed = [&](double lo, double hi, double tb) {
      for (size_t k = 0; k < iso_.size(); ++k) {
        if (int(k) == own) {
          if (tb >= t0 && hi >= iso_[k]) return false;
        } else if (scratch[k] ? lo < iso_[k] : hi >= iso_[k]) {
          return false;
        }
      }
      return true;
    };
    auto skip = [&](double lo, double hi, double ta, double tb) {
      if (!entered) enter(at(s + e * ta));
      return closed(lo, hi, tb);
    };
    walk(s, e, tEnd, [&](const Cell& c) {
      if (!entered) enter(c.value(0.0));
      if (closed(c.lo, c.hi, c.tb)) return false;  // the corners' range bounds the interpolant
      double poly[4], mn, mx;
      c.cubic(poly);
      const double h = c.tb - c.ta;
      if (others) {
        cubicRange(poly, 0.0, h, mn, mx);
        for (size_t k = 0; k < iso_.size(); ++k)
          if (int(k) != own && (scratch[k] ? mn < iso_[k] : mx >= iso_[k])) return hit = true;
      }
      if (own < 0 || c.tb < t0) return false;
      const double level = iso_[size_t(own)], from = c.ta < t0 ? t0 - c.ta : 0.0;
      if (!others || from > 0.0) {
        // Most cells a ray leaves its own surface through stay well below
        // it: a bound settles them without the cubic's critical points.
        if (cubicSurelyBelow(poly, from, h, level - hair(level))) return false;
        cubicRange(poly, from, h, mn, mx);
      }
      return hit = mx >= level;
    }, skip, [&] { return below; });
    return hit;
  }

  // True when hidden(s, e, tEnd, own, t0, ·) is sure to be true because one
  // of the points s + t e, t in ts (those in [t0, tEnd] inside the box),
  // lies well inside a surface (a hair above an iso-value) while the ray
  // enters the box below every iso-value but its own (own material counts
  // wherever it is reached): the walk then meets that surface or one before
  // it. False says nothing. A few point samples where a
  // surface is expected settle most hidden flies without their walk.
  bool surelyHidden(const Vec3d& s, const Vec3d& e, double tEnd, int own, double t0, const double* ts,
                    int count) const {
    double o[3], d[3], tlo, thi;
    if (iso_.empty() || !boxSpan(s, e, tEnd, o, d, tlo, thi)) return false;
    // The walk's own entry test (skip() entering at the first block).
    if (hasOtherIso(own)) {
      const double v0 = at(s + e * tlo);
      for (size_t k = 0; k < iso_.size(); ++k)
        if (int(k) != own && v0 >= iso_[k]) return false;
    }
    for (int j = 0; j < count; ++j) {
      const double t = ts[j];
      if (!(t >= t0 && t >= tlo && t <= thi)) continue;
      const double v = at(s + e * t);
      for (double iso : iso_)
        if (v >= iso + hair(iso)) return true;
    }
    return false;
  }

  // Along the ray s + t e, t in [0, tEnd], the first crossing out of the
  // class s is in for iso-value `iso` (inside: value >= iso): on success
  // tOut is a parameter just on the outside (value < iso) of it, within
  // 1e-12 window units.
  bool firstCrossing(const Vec3d& s, const Vec3d& e, double tEnd, double iso, double& tOut) const {
    const bool startInside = at(s) >= iso;
    bool found = false;
    walk(s, e, tEnd, [&](const Cell& c) {
      if (startInside ? c.lo >= iso : c.hi < iso) return false;
      double poly[4];
      c.cubic(poly);
      auto f = [&](double x) { return ((poly[3] * x + poly[2]) * x + poly[1]) * x + poly[0]; };
      auto crossed = [&](double x) { return (f(x) >= iso) != startInside; };
      double knots[4];
      int nk = 0;
      knots[nk++] = 0.0;
      double roots[2];
      const int nr = criticalPoints(poly, roots);
      for (int r = 0; r < nr; ++r)
        if (roots[r] > 0.0 && roots[r] < c.tb - c.ta) knots[nk++] = roots[r];
      if (nk == 3 && knots[2] < knots[1]) std::swap(knots[1], knots[2]);
      knots[nk++] = c.tb - c.ta;
      for (int k = 0; k + 1 < nk; ++k) {
        double a = knots[k], b = knots[k + 1];
        if (crossed(a)) {
          b = a;
          a = std::max(0.0, a - 1e-12);
        } else if (!crossed(b)) {
          continue;
        } else {
          // Monotone between knots: one crossing, bracketed by [a, b]. The
          // Illinois form of regula falsi keeps the bracket and converges
          // superlinearly; a step that lands outside its interior bisects.
          double fa = f(a) - iso, fb = f(b) - iso;
          int side = 0;
          for (int it = 0; it < 100 && b - a > 1e-13; ++it) {
            double m = fb != fa ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
            if (!(m > a && m < b)) m = 0.5 * (a + b);
            const double fm = f(m) - iso;
            if (crossed(m)) {
              b = m;
              fb = fm;
              if (side == -1) fa *= 0.5;
              side = -1;
            } else {
              a = m;
              fa = fm;
              if (side == 1) fb *= 0.5;
              side = 1;
            }
          }
        }
        tOut = c.ta + (startInside ? b : a);
        return found = true;
      }
      return false;
    }, [&](double lo, double hi, double, double) { return startInside ? lo >= iso : hi < iso; }, [] { return false; });
    return found;
  }

  // The tools for one cell's cubic along a ray (public for their tests).

  // How far past an iso-value a value must lie to be sure of its side: far
  // above the rounding by which two evaluations of one cell's cubic differ.
  static double hair(double iso) { return 1e-6 * (std::abs(iso) + 1.0); }

  // True when the cubic stays below `level` all over [lo, hi], by its
  // Bernstein coefficients there (their largest bounds it): no square root
  // or division. False says nothing. `level` must leave room for rounding.
  static bool cubicSurelyBelow(const double c[4], double lo, double hi, double level) {
    const double h = hi - lo;
    const double a0 = ((c[3] * lo + c[2]) * lo + c[1]) * lo + c[0];
    const double a1 = h * ((3.0 * c[3] * lo + 2.0 * c[2]) * lo + c[1]);
    const double a2 = h * h * (3.0 * c[3] * lo + c[2]);
    const double a3 = h * h * h * c[3];
    constexpr double third = 1.0 / 3.0;
    const double b1 = a0 + a1 * third, b2 = a0 + (2.0 * a1 + a2) * third, b3 = a0 + a1 + a2 + a3;
    return std::max({a0, b1, b2, b3}) < level;
  }

  // Roots of the cubic's derivative, solved stably; returns their number.
  static int criticalPoints(const double c[4], double roots[2]) {
    const double A = 3.0 * c[3], B = 2.0 * c[2], C = c[1];
    int nr = 0;
    if (A == 0.0) {
      if (B != 0.0) roots[nr++] = -C / B;
    } else {
      const double disc = B * B - 4.0 * A * C;
      if (disc >= 0.0) {
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        roots[nr++] = q / A;
        if (q != 0.0) roots[nr++] = C / q;
      }
    }
    return nr;
  }

  // Range of the cubic over [lo, hi]: its ends and critical points.
  static void cubicRange(const double c[4], double lo, double hi, double& mn, double& mx) {
    auto f = [&](double x) { return ((c[3] * x + c[2]) * x + c[1]) * x + c[0]; };
    mn = mx = f(lo);
    const double fh = f(hi);
    mn = std::min(mn, fh);
    mx = std::max(mx, fh);
    double roots[2];
    const int nr = criticalPoints(c, roots);
    for (int r = 0; r < nr; ++r)
      if (roots[r] > lo && roots[r] < hi) {
        const double fr = f(roots[r]);
        mn = std::min(mn, fr);
        mx = std::max(mx, fr);
      }
  }

 private:
  // Whether an iso-value other than `own` (-1: none) is walked for.
  bool hasOtherIso(int own) const { return iso_.size() > (own >= 0 ? 1u : 0u); }

  // One cell of a walk: the ray's parameter range in it, its corners' value
  // range, and the interpolant along the ray.
  struct Cell {
    const float* p;
    size_t sy, sz;
    double u, v, w;     // local coordinates at ta
    double du, dv, dw;  // per unit of t
    double ta, tb, lo, hi;
    double value(double x) const {
      const double a = u + du * x, b = v + dv * x, c = w + dw * x;
      const double c00 = p[0] + a * (p[1] - p[0]), c10 = p[sy] + a * (p[sy + 1] - p[sy]);
      const double c01 = p[sz] + a * (p[sz + 1] - p[sz]), c11 = p[sz + sy] + a * (p[sz + sy + 1] - p[sz + sy]);
      const double c0 = c00 + b * (c10 - c00), c1 = c01 + b * (c11 - c01);
      return c0 + c * (c1 - c0);
    }
    // The interpolant as poly[0] + poly[1] x + poly[2] x^2 + poly[3] x^3, x = t - ta.
    void cubic(double poly[4]) const {
      const double c000 = p[0], c100 = p[1], c010 = p[sy], c110 = p[sy + 1], c001 = p[sz], c101 = p[sz + 1],
                   c011 = p[sz + sy], c111 = p[sz + sy + 1];
      const double k1 = c100 - c000, k2 = c010 - c000, k3 = c001 - c000;
      const double k4 = c110 - c100 - c010 + c000, k5 = c101 - c100 - c001 + c000,
                   k6 = c011 - c010 - c001 + c000;
      const double k7 = c111 - c110 - c101 - c011 + c100 + c010 + c001 - c000;
      const double uv0 = u * v, uv1 = u * dv + v * du, uv2 = du * dv;
      const double uw0 = u * w, uw1 = u * dw + w * du, uw2 = du * dw;
      const double vw0 = v * w, vw1 = v * dw + w * dv, vw2 = dv * dw;
      const double uvw0 = uv0 * w, uvw1 = uv1 * w + uv0 * dw, uvw2 = uv2 * w + uv1 * dw, uvw3 = uv2 * dw;
      poly[0] = c000 + k1 * u + k2 * v + k3 * w + k4 * uv0 + k5 * uw0 + k6 * vw0 + k7 * uvw0;
      poly[1] = k1 * du + k2 * dv + k3 * dw + k4 * uv1 + k5 * uw1 + k6 * vw1 + k7 * uvw1;
      poly[2] = k4 * uv2 + k5 * uw2 + k6 * vw2 + k7 * uvw2;
      poly[3] = k7 * uvw3;
    }
  };

  // Calls visit(cell) for each cell the ray s + t e, t in [0, tEnd] ∩ the
  // box, passes through, in order, until visit returns true. An Amanatides-
  // Woo walk in index space; the parameter stays the window distance. With
  // ranges, the walk goes block by block and skip(lo, hi, ta, tb) — the
  // block's corner range and the ray's span in it — may pass a block by
  // whole; visit then sees only the cells of the blocks it keeps. While
  // below() says the ray lies below every iso-value, the ranges' Below for
  // the smallest one lets the walk leave a cube of blocks no surface reaches
  // in one step, and pass cells whose corners all lie below unread: both
  // skip only what skip and visit would have passed.
  template <typename Visit, typename Skip, typename Below>
  void walk(const Vec3d& s, const Vec3d& e, double tEnd, Visit&& visit, Skip&& skip, Below&& below) const {
    double o[3], d[3], tlo, thi;
    if (!boxSpan(s, e, tEnd, o, d, tlo, thi)) return;
    const long all[2][3] = {{0, 0, 0}, {long(n_[0]) - 2, long(n_[1]) - 2, long(n_[2]) - 2}};
    // A cell's span in t per axis, the same in every block: found once.
    double cellDelta[3];
    for (int a = 0; a < 3; ++a) cellDelta[a] = d[a] != 0 ? 1.0 / std::abs(d[a]) : 0.0;
    if (!ranges_) {
      walkCells(o, d, cellDelta, tlo, thi, all[0], all[1], visit, nullptr);
      return;
    }
    const double B = double(CellRanges::kBlock);
    const auto& nb = ranges_->blocks();
    long block[3], step[3];
    double tMax[3], tDelta[3], ob[3], db[3];
    auto boundary = [&](int a) {  // where the ray leaves block[a] along axis a
      return db[a] > 0   ? (double(block[a] + 1) - ob[a]) / db[a]
             : db[a] < 0 ? (double(block[a]) - ob[a]) / db[a]
                         : std::numeric_limits<double>::infinity();
    };
    for (int a = 0; a < 3; ++a) {
      ob[a] = o[a] / B;
      db[a] = d[a] / B;
      block[a] = std::clamp(long(std::floor(ob[a] + db[a] * tlo)), 0L, long(nb[a]) - 1);
      step[a] = db[a] > 0 ? 1 : db[a] < 0 ? -1 : 0;
      tMax[a] = boundary(a);
      tDelta[a] = cellDelta[a] * B;  // 1 / |d / B|, exactly: B is a power of two
    }
    double ta = tlo;
    for (;;) {
      const double tb = std::min({tMax[0], tMax[1], tMax[2], thi});
      if (tb > ta || (tb == ta && ta == thi)) {
        const size_t i = size_t(block[0]), j = size_t(block[1]), k = size_t(block[2]);
        const size_t g = ranges_->index(i, j, k);
        const bool leap = below_ && below();
        if (leap && below_->clearance[g] >= 2) {
          // Every block within r of this one lies below the level: go to
          // where the ray leaves their cube, and on from the block there.
          const long r = long(below_->clearance[g]) - 1;
          int out = -1;
          double tOut = thi;
          for (int a = 0; a < 3; ++a) {
            if (!step[a]) continue;
            const double face = step[a] > 0 ? double(block[a] + r + 1) : double(block[a] - r);
            const double t = (face - ob[a]) / db[a];
            if (t < tOut) {
              tOut = t;
              out = a;
            }
          }
          if (out < 0) return;  // the ray ends inside the cube
          for (int a = 0; a < 3; ++a) {
            if (a == out) {
              block[a] += step[a] * (r + 1);
            } else if (step[a]) {
              block[a] = std::clamp(long(std::floor(ob[a] + db[a] * tOut)), std::max(0L, block[a] - r),
                                    std::min(long(nb[a]) - 1, block[a] + r));
            }
          }
          if (block[out] < 0 || block[out] > long(nb[out]) - 1) return;
          for (int a = 0; a < 3; ++a) tMax[a] = boundary(a);
          ta = std::max(ta, tOut);
          continue;
        }
        if (!skip(double(ranges_->lo(i, j, k)), double(ranges_->hi(i, j, k)), ta, tb)) {
          long lo[3], hi[3];
          for (int a = 0; a < 3; ++a) {
            lo[a] = block[a] * long(CellRanges::kBlock);
            hi[a] = std::min(lo[a] + long(CellRanges::kBlock) - 1, all[1][a]);
          }
          // skip may have just entered the walk, so ask again.
          const uint64_t* mask = below_ && below() ? below_->cells.data() + g * CellRanges::kCellWords : nullptr;
          if (walkCells(o, d, cellDelta, ta, tb, lo, hi, visit, mask)) return;
        }
      }
      if (tb >= thi) return;
      // The next axis as in walkCells.
      const bool y = tMax[1] < tMax[0];
      const bool z = tMax[2] < (y ? tMax[1] : tMax[0]);
      const bool x = !y && !z, yy = y && !z;
      block[0] += x ? step[0] : 0;
      block[1] += yy ? step[1] : 0;
      block[2] += z ? step[2] : 0;
      if ((block[0] < 0) | (block[0] > long(nb[0]) - 1) | (block[1] < 0) | (block[1] > long(nb[1]) - 1) |
          (block[2] < 0) | (block[2] > long(nb[2]) - 1))
        return;
      tMax[0] += x ? tDelta[0] : 0.0;
      tMax[1] += yy ? tDelta[1] : 0.0;
      tMax[2] += z ? tDelta[2] : 0.0;
      ta = std::max(ta, tb);
    }
  }

  // The ray s + t e in index space (o + t d) and its span [tlo, thi] inside
  // the box, t in [0, tEnd]; false when it misses the box.
  bool boxSpan(const Vec3d& s, const Vec3d& e, double tEnd, double o[3], double d[3], double& tlo,
               double& thi) const {
    tlo = 0.0;
    thi = tEnd;
    for (int a = 0; a < 3; ++a) {
      o[a] = s[a] * ipw_[a];
      d[a] = e[a] * ipw_[a];
      const double top = double(n_[a] - 1);
      if (d[a] == 0.0) {
        if (o[a] < 0.0 || o[a] > top) return false;
        continue;
      }
      double ta = (0.0 - o[a]) / d[a], tb = (top - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      tlo = std::max(tlo, ta);
      thi = std::min(thi, tb);
    }
    return tlo <= thi;
  }

  // The cell walk over t in [tlo, thi], cells clamped to [lo, hi] per axis
  // (the whole grid, or one block, whose span the caller gives); true when
  // visit stopped it. tDelta: 1 / |d| per axis (0 where d is 0). With
  // `mask` (the block's Below::cells), cells whose bit is clear are passed
  // without a visit.
  template <typename Visit>
  bool walkCells(const double o[3], const double d[3], const double tDelta[3], double tlo, double thi,
                 const long lo[3], const long hi[3], Visit&& visit, const uint64_t* mask) const {
    long cell[3], step[3];
    double tMax[3];
    for (int a = 0; a < 3; ++a) {
      cell[a] = std::clamp(long(std::floor(o[a] + d[a] * tlo)), lo[a], hi[a]);
      step[a] = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
      tMax[a] = d[a] > 0   ? (double(cell[a] + 1) - o[a]) / d[a]
                : d[a] < 0 ? (double(cell[a]) - o[a]) / d[a]
                           : std::numeric_limits<double>::infinity();
    }
    Cell c;
    c.sy = stride_[1];
    c.sz = stride_[2];
    c.du = d[0];
    c.dv = d[1];
    c.dw = d[2];
    // The loop's state in scalars, stepped without branches: with arrays
    // indexed by the axis, each step waited on the last one's store.
    constexpr long K = long(CellRanges::kBlock);
    long c0 = cell[0], c1 = cell[1], c2 = cell[2];
    const long s0 = step[0], s1 = step[1], s2 = step[2];
    double t0 = tMax[0], t1 = tMax[1], t2 = tMax[2];
    const double d0 = tDelta[0], d1 = tDelta[1], d2 = tDelta[2];
    // The cell's bit in the block's mask: x + K y + K² z from the block's corner.
    long bit = (c0 - lo[0]) + K * ((c1 - lo[1]) + K * (c2 - lo[2]));
    const long b1 = s1 * K, b2 = s2 * K * K;
    double ta = tlo;
    for (;;) {
      const double tb = std::min({t0, t1, t2, thi});
      const bool unmasked = !mask || (mask[size_t(bit) / 64] >> (size_t(bit) % 64) & 1);
      if (unmasked && (tb > ta || (tb == ta && ta == thi))) {
        c.p = data_ + size_t(c0) + stride_[1] * size_t(c1) + stride_[2] * size_t(c2);
        c.ta = ta;
        c.tb = tb;
        c.u = o[0] + d[0] * ta - double(c0);
        c.v = o[1] + d[1] * ta - double(c1);
        c.w = o[2] + d[2] * ta - double(c2);
        const float* p = c.p;
        const size_t sy = c.sy, sz = c.sz;
        c.lo = std::min({p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]});
        c.hi = std::max({p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]});
        if (visit(static_cast<const Cell&>(c))) return true;
      }
      if (tb >= thi) return false;
      // The axis whose boundary comes first, ties to the lower axis, chosen
      // without branches: which axis is next is a coin toss for the branch
      // predictor, and a view takes millions of these steps.
      const bool y = t1 < t0;
      const bool z = t2 < (y ? t1 : t0);
      const bool x = !y && !z, yy = y && !z;
      c0 += x ? s0 : 0;
      c1 += yy ? s1 : 0;
      c2 += z ? s2 : 0;
      if ((c0 < lo[0]) | (c0 > hi[0]) | (c1 < lo[1]) | (c1 > hi[1]) | (c2 < lo[2]) | (c2 > hi[2])) return false;
      t0 += x ? d0 : 0.0;
      t1 += yy ? d1 : 0.0;
      t2 += z ? d2 : 0.0;
      bit += x ? s0 : yy ? b1 : b2;
      ta = std::max(ta, tb);
    }
  }

  const float* data_;
  const std::vector<double>& iso_;
  Vec3d ipw_;
  const CellRanges* ranges_ = nullptr;
  std::shared_ptr<const CellRanges::Below> below_;
  size_t n_[3] = {0, 0, 0};
  size_t stride_[3] = {0, 0, 0};
  bool walkable_ = true;
};


// The particle's own iso-value (the one nearest the value at p) and its
// surface point: along the gradient line through p (Volume::gradient),
// within half a voxel either way, the nearest crossing of that iso-value,
// just outside it (value < iso). Found exactly by the walk, so thin sheets
// and specks count. Without such a crossing (the particle is farther from
// its surface, or on a plateau of voxels exactly at the iso-value, which
// count as inside), s = p and -1: no own iso-value. `voxel`: the volume's
// mean voxel in window units.
constexpr double kSurfaceReachVoxels = 0.5;
int surfacePoint(const Volume& vol, const TrilinearField& f, const std::vector<double>& iso, const Vec3d& p,
                 double voxel, Vec3d& s);

// The near field of one fly at p: its surface point s (surfacePoint), and
// whether the line of sight from s towards the eye meets one of the
// iso-surfaces within `length` (window units; it also ends at a perspective
// eye), own material within `tolerance` of s forgiven. `scratch` holds one
// byte per iso-value.
bool nearFieldWalk(const Volume& vol, const TrilinearField& f, const std::vector<double>& iso, const Vec3d& p,
                   const Camera& cam, double length, double tolerance, uint8_t* scratch, Vec3d& s);

// Every fly's surface point and own iso-value (surfacePoint): they depend on
// the flies, the volume and the iso-values, not on the view, so views after
// the first walk from them as found (view/view_invariants.h keeps them).
struct SurfaceAnchors {
  std::vector<Vec3d> point;
  std::vector<int> own;
  std::vector<uint8_t> found;  // 1 where point and own are filled in
};
// Fills in the anchors of the flies with want[i] != 0 (null: all) that are
// not found yet, sizing `into` for the flies first.
void findSurfaceAnchors(const Volume& vol, const std::vector<double>& iso, const std::vector<Vec3f>& position,
                        const std::vector<uint8_t>* want, int threads, SurfaceAnchors& into);

// Own material this close to a surface point along its ray does not hide it
// (voxels): the trilinear surface is only C0, and a ray leaving it at a
// grazing angle can run just under it for a fraction of a voxel. Measured
// for the truth (kTruthToleranceVoxels in ray_truth.h); the visibility
// stage's near-field check uses the same number, so the two walks agree.
constexpr double kOwnMaterialToleranceVoxels = 0.25;

// Per fly with candidate[i] != 0: 1 when, from its surface point, the ray
// towards the eye meets one of the iso-surfaces within `length` (window
// units, infinity = to where the ray leaves the data; own material within
// `tolerance` of the surface point forgiven, as the truth does), else 0.
// `anchors`, when given, holds every candidate's surface point.
// The answer does not depend on `threads`, nor on `ranges` (the volume's
// CellRanges, which only make long walks cheap), nor on `anchors` (the
// flies' surface points for these iso-values, found beforehand).
// With a `domain`, the surfaces count only as far as the domain reaches from
// the fly towards the eye: a surface a clip or region took away hides nothing.
std::vector<uint8_t> nearFieldHidden(const Volume& vol, const std::vector<double>& iso,
                                     const std::vector<Vec3f>& position, const std::vector<uint8_t>& candidate,
                                     const Camera& cam, double length, double tolerance, int threads,
                                     const FlyDomain* domain = nullptr, const CellRanges* ranges = nullptr,
                                     const SurfaceAnchors* anchors = nullptr);

}  // namespace vf
