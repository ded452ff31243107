#include "particles/domain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "volume/label_distance.h"
#include "volume/volume.h"

namespace vf {

FlyDomain::FlyDomain(const Volume& frame) {
  // Window to patient is affine: read it off at the origin and the axes.
  b_ = frame.windowToPatient(Vec3d(0.0));
  for (int c = 0; c < 3; ++c) {
    Vec3d e(0.0);
    e[c] = 1.0;
    const Vec3d col = frame.windowToPatient(e) - b_;
    for (int r = 0; r < 3; ++r) a_[r][c] = col[r];
  }
  aInverse_ = a_.inverse();
  Mat3d q;
  Vec3d eigen;
  openvdb::math::diagonalizeSymmetricMatrix(a_.transpose() * a_, q, eigen);
  // A hair more than the largest singular value: the ball test stays on the safe side.
  stretch_ = std::sqrt(std::max({eigen[0], eigen[1], eigen[2], 0.0})) * (1.0 + 1e-9);
}

bool FlyDomain::excludesBall(const Vec3d& window, double radius) const {
  if (parts_.empty()) return false;
  const Vec3d p = toPatient(window);
  const double mm = radius * stretch_;
  for (const auto& part : parts_)
    if (part->excludesBall(p, mm)) return true;
  return false;
}

WindowBox WindowBox::intersect(const WindowBox& o) const {
  WindowBox r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = std::max(lo[a], o.lo[a]);
    r.hi[a] = std::min(hi[a], o.hi[a]);
  }
  return r;
}

bool WindowBox::contains(const WindowBox& o) const {
  for (int a = 0; a < 3; ++a)
    if (o.lo[a] < lo[a] || o.hi[a] > hi[a]) return false;
  return true;
}

WindowBox FlyDomain::windowBounds(const Vec3d& extent) const {
  WindowBox box{Vec3d(0.0), extent};
  for (const auto& part : parts_) {
    if (box.empty()) break;
    box = box.intersect(part->bounds(*this, box));
  }
  return box;
}

bool FlyDomain::contains(const Vec3d& window) const {
  if (parts_.empty()) return true;
  const Vec3d p = toPatient(window);
  for (const auto& part : parts_)
    if (!part->contains(p)) return false;
  return true;
}

double FlyDomain::reach(const Vec3d& from, const Vec3d& dir, double length, double step) const {
  if (parts_.empty() || !(step > 0)) return length;
  for (double t = step; t < length; t += step)
    if (!contains(from + dir * t)) return std::max(0.0, t - step);
  return contains(from + dir * length) ? length : std::max(0.0, length - step);
}

size_t keepInside(Swarm& swarm, const FlyDomain& d, const std::vector<Vec3f>* before,
                  const std::vector<Vec3f>* beforeNormals) {
  if (d.empty()) return 0;
  const bool sameFlies = before && beforeNormals && before->size() == swarm.size();
  std::vector<uint8_t> keep(swarm.size(), 1);
  size_t removed = 0;
  for (size_t i = 0; i < swarm.size(); ++i) {
    if (d.contains(Vec3d(swarm.position[i]))) continue;
    if (sameFlies && d.contains(Vec3d((*before)[i]))) {
      swarm.position[i] = (*before)[i];
      swarm.normal[i] = (*beforeNormals)[i];
      continue;
    }
    keep[i] = 0;
    ++removed;
  }
  if (removed) swarm.compact(keep);
  return removed;
}

namespace {

// An empty box: what a part that holds no point bounds.
const WindowBox kNothing{Vec3d(1.0), Vec3d(0.0)};

// The window box of patient points (the corners of a patient-space box).
WindowBox windowBoxOf(const FlyDomain& d, const std::vector<Vec3d>& lps) {
  if (lps.empty()) return kNothing;
  WindowBox b{Vec3d(std::numeric_limits<double>::infinity()), Vec3d(-std::numeric_limits<double>::infinity())};
  for (const Vec3d& p : lps) {
    const Vec3d w = d.toWindow(p);
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], w[a]);
      b.hi[a] = std::max(b.hi[a], w[a]);
    }
  }
  return b;
}

std::vector<Vec3d> cornersOf(const Vec3d& lo, const Vec3d& hi) {
  std::vector<Vec3d> c;
  for (int n = 0; n < 8; ++n) c.emplace_back(n & 1 ? hi[0] : lo[0], n & 2 ? hi[1] : lo[1], n & 4 ? hi[2] : lo[2]);
  return c;
}

// The box of the part of `b` where g·w <= h: the box's corners on that side
// and the points where its edges cross the plane are the vertices of that
// convex piece, so their box is exact.
WindowBox halfSpaceBox(const WindowBox& b, const Vec3d& g, double h) {
  const std::vector<Vec3d> c = cornersOf(b.lo, b.hi);
  std::vector<Vec3d> pts;
  for (const Vec3d& p : c)
    if (g.dot(p) <= h) pts.push_back(p);
  for (int a = 0; a < 3; ++a)
    for (int n = 0; n < 8; ++n) {
      if (n & (1 << a)) continue;
      const Vec3d &p = c[size_t(n)], &q = c[size_t(n | (1 << a))];
      const double fp = g.dot(p) - h, fq = g.dot(q) - h;
      if ((fp <= 0.0) == (fq <= 0.0)) continue;
      Vec3d x = p;
      x[a] = std::clamp(p[a] + (q[a] - p[a]) * fp / (fp - fq), b.lo[a], b.hi[a]);
      pts.push_back(x);
    }
  if (pts.empty()) return kNothing;
  WindowBox r{pts[0], pts[0]};
  for (const Vec3d& p : pts)
    for (int a = 0; a < 3; ++a) {
      r.lo[a] = std::min(r.lo[a], p[a]);
      r.hi[a] = std::max(r.hi[a], p[a]);
    }
  return r;
}

class BoxPart : public FlyDomain::Part {
 public:
  BoxPart(const Vec3d& lo, const Vec3d& hi, double margin, bool inside)
      : lo_(lo - Vec3d(margin)), hi_(hi + Vec3d(margin)), inside_(inside) {}
  bool contains(const Vec3d& p) const override {
    bool in = true;
    for (int a = 0; a < 3; ++a) in = in && p[a] >= lo_[a] && p[a] <= hi_[a];
    return in == inside_;
  }
  WindowBox bounds(const FlyDomain& d, const WindowBox& within) const override {
    if (!inside_) return within;
    for (int a = 0; a < 3; ++a)
      if (lo_[a] > hi_[a]) return kNothing;  // shrunk away by a negative margin
    return windowBoxOf(d, cornersOf(lo_, hi_)).intersect(within);
  }
  bool excludesBall(const Vec3d& p, double r) const override {
    if (inside_) {
      double gap2 = 0.0;  // squared distance from p to the box
      for (int a = 0; a < 3; ++a) {
        const double g = std::max({lo_[a] - p[a], p[a] - hi_[a], 0.0});
        gap2 += g * g;
      }
      return gap2 > r * r;
    }
    for (int a = 0; a < 3; ++a)
      if (!(p[a] - lo_[a] > r && hi_[a] - p[a] > r)) return false;
    return true;
  }

 private:
  Vec3d lo_, hi_;
  bool inside_;
};

class SpherePart : public FlyDomain::Part {
 public:
  SpherePart(const Vec3d& c, double r, bool inside) : c_(c), r2_(r > 0 ? r * r : 0.0), inside_(inside) {}
  bool contains(const Vec3d& p) const override { return ((p - c_).lengthSqr() <= r2_) == inside_; }
  // Along window axis a the sphere reaches r·|row a| either side of its
  // centre (w = M(p − b) is linear in p).
  WindowBox bounds(const FlyDomain& d, const WindowBox& within) const override {
    if (!inside_) return within;
    const Mat3d& m = d.toWindowLinear();
    const Vec3d c = d.toWindow(c_);
    const double r = std::sqrt(r2_);
    WindowBox b;
    for (int a = 0; a < 3; ++a) {
      const double half = r * Vec3d(m[a][0], m[a][1], m[a][2]).length();
      b.lo[a] = c[a] - half;
      b.hi[a] = c[a] + half;
    }
    return b.intersect(within);
  }
  bool excludesBall(const Vec3d& p, double r) const override {
    const double d = (p - c_).length(), radius = std::sqrt(r2_);
    return inside_ ? d > radius + r : d + r < radius;
  }

 private:
  Vec3d c_;
  double r2_;
  bool inside_;
};

class LabelPart : public FlyDomain::Part {
 public:
  LabelPart(std::shared_ptr<const LabelDistance> d, double margin, bool inside)
      : d_(std::move(d)), margin_(margin), inside_(inside) {}
  bool contains(const Vec3d& p) const override { return (d_->at(p) <= margin_) == inside_; }
  WindowBox bounds(const FlyDomain& d, const WindowBox& within) const override {
    if (!inside_ || !(margin_ < d_->farValue())) return within;
    return windowBoxOf(d, d_->cornersAtMost(margin_)).intersect(within);
  }
  bool excludesBall(const Vec3d& p, double r) const override { return d_->ballBeyond(p, r, margin_, inside_); }

 private:
  std::shared_ptr<const LabelDistance> d_;
  double margin_;
  bool inside_;
};

class ClipPart : public FlyDomain::Part {
 public:
  ClipPart(const Vec3d& point, std::vector<Vec3d> normals) : point_(point), normals_(std::move(normals)) {}
  bool contains(const Vec3d& p) const override {
    for (const Vec3d& n : normals_)
      if (n.dot(p - point_) <= 0.0) return true;
    return false;
  }
  // A point is kept when it is on the near side of any plane, so the kept
  // part is the union of the half-spaces n·(a·w + b − point) <= 0.
  WindowBox bounds(const FlyDomain& d, const WindowBox& within) const override {
    WindowBox u = kNothing;
    const Mat3d at = d.toPatientLinear().transpose();
    const Vec3d b = d.toPatient(Vec3d(0.0));
    for (const Vec3d& n : normals_) {
      const WindowBox h = halfSpaceBox(within, at * n, n.dot(point_ - b));
      if (h.empty()) continue;
      if (u.empty()) {
        u = h;
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        u.lo[c] = std::min(u.lo[c], h.lo[c]);
        u.hi[c] = std::max(u.hi[c], h.hi[c]);
      }
    }
    return u;
  }
  bool excludesBall(const Vec3d& p, double r) const override {
    for (const Vec3d& n : normals_)
      if (!(n.dot(p - point_) > r * n.length())) return false;
    return true;
  }

 private:
  Vec3d point_;
  std::vector<Vec3d> normals_;
};

}  // namespace

std::shared_ptr<const FlyDomain::Part> boxPart(const Vec3d& lo, const Vec3d& hi, double marginMm, bool inside) {
  return std::make_shared<BoxPart>(lo, hi, marginMm, inside);
}
std::shared_ptr<const FlyDomain::Part> spherePart(const Vec3d& centre, double radiusMm, double marginMm, bool inside) {
  return std::make_shared<SpherePart>(centre, radiusMm + marginMm, inside);
}
std::shared_ptr<const FlyDomain::Part> labelPart(std::shared_ptr<const LabelDistance> distance, double marginMm,
                                                 bool inside) {
  return std::make_shared<LabelPart>(std::move(distance), marginMm, inside);
}
std::shared_ptr<const FlyDomain::Part> clipPart(const Vec3d& point, const std::vector<Vec3d>& normals) {
  return std::make_shared<ClipPart>(point, normals);
}

}  // namespace vf
