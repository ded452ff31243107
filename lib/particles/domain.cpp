#include "particles/domain.h"

#include <algorithm>
#include <cmath>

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

class BoxPart : public FlyDomain::Part {
 public:
  BoxPart(const Vec3d& lo, const Vec3d& hi, double margin, bool inside)
      : lo_(lo - Vec3d(margin)), hi_(hi + Vec3d(margin)), inside_(inside) {}
  bool contains(const Vec3d& p) const override {
    bool in = true;
    for (int a = 0; a < 3; ++a) in = in && p[a] >= lo_[a] && p[a] <= hi_[a];
    return in == inside_;
  }

 private:
  Vec3d lo_, hi_;
  bool inside_;
};

class SpherePart : public FlyDomain::Part {
 public:
  SpherePart(const Vec3d& c, double r, bool inside) : c_(c), r2_(r > 0 ? r * r : 0.0), inside_(inside) {}
  bool contains(const Vec3d& p) const override { return ((p - c_).lengthSqr() <= r2_) == inside_; }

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
