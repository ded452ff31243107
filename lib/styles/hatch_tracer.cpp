#include "styles/hatch_tracer.h"

#include "particles/domain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "surface/curvature.h"

namespace vf {

HatchTracer::HatchTracer(const Swarm& swarm, const Volume& volume, double iso, const HatchSettings& s,
                         double spacing, int threads)
    : swarm_(swarm), volume_(volume), iso_(iso), s_(s) {
  if (s_.useField) s_.direction = HatchSettings::Direction::Field;
  s_.useField = s_.direction == HatchSettings::Direction::Field;
  const bool view = s_.direction == HatchSettings::Direction::Silhouette || s_.direction == HatchSettings::Direction::IsoDepth;
  if (view && !s_.camera) internalError("HatchTracer: contours need the camera");
  if (s_.direction == HatchSettings::Direction::Silhouette && !s_.curvature)
    internalError("HatchTracer: silhouettes need the curvature field");
  if (s_.useField) {
    swarm.require("d1", "hatching along the field");
    swarm.require("d2", "hatching along the field");
  }
  radius_ = s_.fieldRadius > 0 ? s_.fieldRadius : 1.5 * (spacing > 0 ? spacing : s_.length);
  // A segment on the silhouette links to a shown fly beside it; where the
  // view hides a run of grazing flies (the trilinear surface's facets turn
  // single ones away) a wider reach keeps the stroke whole.
  linkRadius_ = s_.snapToSilhouette ? std::max(radius_, kSilhouetteLinkSpacings * (spacing > 0 ? spacing : s_.length))
                                    : radius_;
  grid_.build(swarm.position, float(linkRadius_), threads);
}

bool HatchTracer::tangent(const Vec3d& p, const Vec3d& d, Vec3d& out) const {
  Vec3d g = volume_.gradient(p);
  const double gl = g.length();
  if (!(gl > 0)) return false;
  g /= gl;
  out = d - g * d.dot(g);
  const double l = out.length();
  // A direction (nearly) along the normal has no tangent part to follow:
  // the hatch stops there rather than scribble (figure 5.12's problem area).
  if (!(l > 1e-3 * d.length())) return false;
  out /= l;
  return true;
}

bool HatchTracer::pullToSurface(const Vec3d& p, double gradientFloor, Vec3d& out) const {
  const Vec3d g = volume_.gradient(p);
  const double g2 = g.lengthSqr();
  // A low-gradient speck: one Newton step from here can land anywhere.
  if (!(g2 > gradientFloor * gradientFloor)) return false;
  // Values are normalised (Volume), like the iso-value.
  const double f = double(volume_.value(p)) - iso_;
  const Vec3d move = g * (f / g2);
  if (!(move.length() <= kMaxReprojectStep * s_.length)) return false;
  out = p - move;
  return surfaceDistanceVoxels(out) <= kReprojectToleranceVoxels;
}

double HatchTracer::surfaceDistanceVoxels(const Vec3d& p) const {
  const Vec3d g = volume_.gradient(p);
  const double gl = g.length();
  if (!(gl > 0)) return std::numeric_limits<double>::infinity();
  const double f = double(volume_.value(p)) - iso_;
  return std::abs(f) / gl / volume_.meanVoxelInWindow();
}

bool HatchTracer::fieldDirection(const Vec3d& p, const Vec3d& current, Vec3d& d) const {
  Vec3d sum(0, 0, 0);
  const float r2 = float(radius_ * radius_);
  grid_.forEachNear(Vec3f(float(p.x()), float(p.y()), float(p.z())), [&](uint32_t j, const Vec3f& q) {
    const float dist2 = (Vec3f(float(p.x()), float(p.y()), float(p.z())) - q).lengthSqr();
    if (dist2 >= r2) return;
    const double w = 1.0 - std::sqrt(double(dist2) / double(r2));
    const Vec3d a(swarm_.d1[j]), b(swarm_.d2[j]);
    const double da = a.dot(current), db = b.dot(current);
    const Vec3d best = std::abs(da) >= std::abs(db) ? (da >= 0 ? a : -a) : (db >= 0 ? b : -b);
    sum += best * w;
  });
  return tangent(p, sum, d);
}

bool HatchTracer::startDirection(size_t fly, bool second, Vec3d& d) const {
  const Vec3d p(swarm_.position[fly]);
  if (s_.useField) return tangent(p, second ? Vec3d(swarm_.d2[fly]) : Vec3d(swarm_.d1[fly]), d);
  if (s_.direction != HatchSettings::Direction::Preferred) return viewDirection(p, d);
  return fixedDirection(p, second, d);
}

bool HatchTracer::fixedDirection(const Vec3d& p, bool second, Vec3d& d) const {
  Vec3d t;
  if (!tangent(p, s_.preferred, t)) return false;
  if (!second) {
    d = t;
    return true;
  }
  // The cross direction at this point: the normal × the projected preferred
  // direction (5.3.1), already in the tangent plane.
  const Vec3d g = volume_.gradient(p);
  return tangent(p, g.cross(t), d);
}

bool HatchTracer::viewDirection(const Vec3d& p, Vec3d& d) const {
  const Vec3d e = s_.camera->toEye(p);
  Vec3d g = volume_.gradient(p);
  const double gl = g.length();
  if (!(gl > 0)) return false;
  const Vec3d n = g / -gl;
  if (s_.direction == HatchSettings::Direction::IsoDepth) return tangent(p, n.cross(e), d);
  const CurvatureData c = s_.curvature->at(p, n, 1.0);
  if (!c.valid) return false;
  const Vec3d se = c.k1 * (c.kappa1 * c.k1.dot(e)) + c.k2 * (c.kappa2 * c.k2.dot(e));
  return tangent(p, n.cross(se), d);
}

bool HatchTracer::direct(const Vec3d& p, bool second, const Vec3d& current, Vec3d& d) const {
  switch (s_.direction) {
    case HatchSettings::Direction::Field: return fieldDirection(p, current, d);
    case HatchSettings::Direction::Preferred: return fixedDirection(p, second, d);
    default: return viewDirection(p, d);
  }
}

void HatchTracer::walk(Vec3d p, Vec3d d, bool second, int steps, double gradientFloor, std::vector<Vec3d>& out) const {
  for (int k = 0; k < steps; ++k) {
    Vec3d t;
    if (!direct(p, second, d, t)) return;
    // Keep heading the same way along an unoriented field or line.
    if (t.dot(d) < 0) t = -t;
    Vec3d q = p + t * s_.length;
    // Where reprojection fails the trace ends: better a short hatch than a
    // long straight stroke to wherever the step flung the point.
    if (s_.reproject && !pullToSurface(q, gradientFloor, q)) return;
    if (!std::isfinite(q.x() + q.y() + q.z())) return;
    if (s_.domain && !s_.domain->contains(q)) return;
    out.push_back(q);
    d = t;
    p = q;
  }
}

int32_t HatchTracer::nearestFly(const Vec3d& p) const {
  int32_t best = -1;
  float bestD = float(linkRadius_ * linkRadius_);
  const Vec3f pf(float(p.x()), float(p.y()), float(p.z()));
  grid_.forEachNear(pf, [&](uint32_t j, const Vec3f& q) {
    if (s_.linkable && !s_.linkable(j)) return;
    const float d = (pf - q).lengthSqr();
    if (d < bestD || (d == bestD && int32_t(j) < best)) {
      bestD = d;
      best = int32_t(j);
    }
  });
  return best;
}

HatchTracer::Snap HatchTracer::silhouettePoint(const Vec3d& p0, double reach, Vec3d& out) const {
  auto facing = [&](const Vec3d& q, Vec3d& n) {
    const Vec3d g = volume_.gradient(q);
    const double gl = g.length();
    if (!(gl > 0)) return false;
    n = g / -gl;
    return true;
  };
  const double step = 0.25 * s_.length;
  const double floor = kGradientFloor * volume_.gradient(p0).length();
  Vec3d p = p0, n;
  if (!facing(p, n)) return Snap::Failed;
  double f = n.dot(s_.camera->toEye(p));
  const double sign = f >= 0 ? 1.0 : -1.0;
  for (double walked = 0; walked < reach; walked += step) {
    // Along the surface, the way n·e falls towards 0: against e's tangent
    // part when the fly faces the eye, with it when it faces away.
    const Vec3d e = s_.camera->toEye(p);
    Vec3d t = e - n * e.dot(n);
    const double tl = t.length();
    if (!(tl > 1e-12)) return Snap::Failed;
    Vec3d q = p - t * (sign * step / tl);
    if (!pullToSurface(q, floor, q)) return Snap::Failed;
    Vec3d nq;
    if (!facing(q, nq)) return Snap::Failed;
    const double fq = nq.dot(s_.camera->toEye(q));
    if ((fq >= 0 ? 1.0 : -1.0) != sign) {
      const double a = f / (f - fq);  // where n·e crosses 0 between p and q
      out = p + (q - p) * a;
      if (!pullToSurface(out, floor, out)) out = p + (q - p) * a;
      return Snap::Found;
    }
    p = q;
    n = nq;
    f = fq;
  }
  return Snap::OutOfReach;
}

HatchTracer::Hatch HatchTracer::trace(size_t fly, bool second) const {
  Vec3d d;
  if (!startDirection(fly, second, d)) return {};
  const Vec3d start(swarm_.position[fly]);
  if (s_.snapToSilhouette && s_.direction == HatchSettings::Direction::Silhouette) {
    // A fly farther than a few pieces from any silhouette draws nothing:
    // the pieces near it cover the line.
    Vec3d on, don;
    const Snap snap = silhouettePoint(start, 10.0 * s_.length * double(s_.segments), on);
    if (snap == Snap::OutOfReach) return {};
    if (snap == Snap::Found && viewDirection(on, don)) {
      Hatch h = traceFrom(on, don, second);
      // Where the line cannot be followed from the silhouette point (a
      // crease), the piece starts at its fly as before.
      if (h.points.size() > size_t(s_.segments / 2)) return h;
    }
  }
  return traceFrom(start, d, second);
}

HatchTracer::Hatch HatchTracer::traceAtFly(size_t fly, bool second) const {
  Vec3d d;
  if (!startDirection(fly, second, d)) return {};
  return traceFrom(Vec3d(swarm_.position[fly]), d, second);
}

HatchTracer::Hatch HatchTracer::traceFrom(const Vec3d& start, const Vec3d& d, bool second) const {
  Hatch h;
  const int back = s_.segments / 2, forward = s_.segments - back;
  std::vector<Vec3d> fwd, bwd;
  const double floor = kGradientFloor * volume_.gradient(start).length();
  walk(start, d, second, forward, floor, fwd);
  walk(start, -d, second, back, floor, bwd);
  h.points.reserve(fwd.size() + bwd.size() + 1);
  for (auto it = bwd.rbegin(); it != bwd.rend(); ++it) h.points.push_back(*it);
  h.start = h.points.size();
  h.points.push_back(start);
  h.points.insert(h.points.end(), fwd.begin(), fwd.end());
  for (size_t k = 0; k + 1 < h.points.size(); ++k)
    h.segmentFly.push_back(nearestFly((h.points[k] + h.points[k + 1]) * 0.5));
  return h;
}

}  // namespace vf
