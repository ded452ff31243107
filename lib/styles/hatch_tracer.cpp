#include "styles/hatch_tracer.h"

#include "particles/domain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "surface/curvature.h"
#include "surface/smooth_field.h"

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
  const bool hatching = s_.direction == HatchSettings::Direction::Preferred || s_.useField;
  if (hatching && s_.maxTurnDegrees > 0 && s_.maxTurnDegrees < 180)
    minTurnCosine_ = std::cos(s_.maxTurnDegrees * M_PI / 180.0);
  if (s_.useField && s_.fallback.kind != HatchSettings::Fallback::Kind::None) {
    swarm.require("rho", "hatching with a fallback direction");
    if (s_.fallback.kind == HatchSettings::Fallback::Kind::ViewUp) {
      if (!s_.camera) internalError("HatchTracer: the view-up fallback needs the camera");
      s_.fallback.vector = s_.camera->up();
      s_.fallback.second = s_.camera->right();
    }
    if (!(s_.fallback.rhoFull > 0)) internalError("HatchTracer: fallback.rhoFull must be positive");
  }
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

bool HatchTracer::pullToSurface(const Vec3d& p, double gradientFloor, Vec3d& out, int keepAxis) const {
  Vec3d g = volume_.gradient(p);
  if (keepAxis >= 0) g[keepAxis] = 0.0;  // the step stays in that axis's plane
  const double g2 = g.lengthSqr();
  // A low-gradient speck: one Newton step from here can land anywhere.
  if (!(g2 > gradientFloor * gradientFloor)) return false;
  // Values are normalised (Volume), like the iso-value.
  const double f = double(volume_.value(p)) - iso_;
  const Vec3d move = g * (f / g2);
  if (!(move.length() <= kMaxReprojectStep * s_.length)) return false;
  out = p - move;
  if (keepAxis >= 0) {
    out[keepAxis] = p[keepAxis];
    if (!insideData(out)) return false;
  }
  return surfaceDistanceVoxels(out) <= kReprojectToleranceVoxels;
}

bool HatchTracer::insideData(const Vec3d& p) const {
  const Vec3d& e = volume_.windowExtent();
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= 0.0 && p[k] <= e[k])) return false;
  return true;
}

double HatchTracer::surfaceDistanceVoxels(const Vec3d& p) const {
  const Vec3d g = volume_.gradient(p);
  const double gl = g.length();
  if (!(gl > 0)) return std::numeric_limits<double>::infinity();
  const double f = double(volume_.value(p)) - iso_;
  return std::abs(f) / gl / volume_.meanVoxelInWindow();
}

Vec3d HatchTracer::fallbackDirection(const Vec3d& n) const {
  // Where the surface faces within 45° of along the vector its projection
  // is short and turns fast: `second` takes over there. The switch is hard,
  // not a blend: a blend would run diagonal to both (a box's bottom face
  // would meet its sides in a band of hatches at 45° to either).
  const Vec3d fixed = crossfield::fixedTangent(n);
  const Vec3d a = s_.fallback.vector - n * n.dot(s_.fallback.vector);
  if (a.length() >= M_SQRT1_2) return a / a.length();
  return crossfield::tangentUnit(s_.fallback.second, n, fixed);
}

double HatchTracer::fieldTrust(const Vec3d& p) const {
  const Vec3f pf(float(p.x()), float(p.y()), float(p.z()));
  const float r2 = float(radius_ * radius_);
  double wsum = 0, rsum = 0;
  grid_.forEachNear(pf, [&](uint32_t j, const Vec3f& q) {
    const float dist2 = (pf - q).lengthSqr();
    if (dist2 >= r2) return;
    const double w = 1.0 - std::sqrt(double(dist2) / double(r2));
    wsum += w;
    rsum += w * reliability(j);
  });
  return trustOf(wsum, rsum);
}

double HatchTracer::reliability(uint32_t fly) const {
  const float rho = swarm_.rho[fly];
  return std::isfinite(rho) ? std::clamp(double(rho), 0.0, 1.0) : 0.0;
}

double HatchTracer::trustOf(double weight, double weightedRho) const {
  if (!(weight > 0)) return -1.0;
  return std::min(1.0, weightedRho / weight / s_.fallback.rhoFull);
}

bool HatchTracer::fieldDirection(const Vec3d& p, bool second, const Vec3d& current, Vec3d& d) const {
  Vec3d sum(0, 0, 0);
  const float r2 = float(radius_ * radius_);
  // With a fallback the same neighbours give the field's trust.
  const bool trusting = s_.fallback.kind != HatchSettings::Fallback::Kind::None;
  double wsum = 0, rsum = 0;
  grid_.forEachNear(Vec3f(float(p.x()), float(p.y()), float(p.z())), [&](uint32_t j, const Vec3f& q) {
    const float dist2 = (Vec3f(float(p.x()), float(p.y()), float(p.z())) - q).lengthSqr();
    if (dist2 >= r2) return;
    const double w = 1.0 - std::sqrt(double(dist2) / double(r2));
    const Vec3d a(swarm_.d1[j]), b(swarm_.d2[j]);
    const double da = a.dot(current), db = b.dot(current);
    const Vec3d best = std::abs(da) >= std::abs(db) ? (da >= 0 ? a : -a) : (db >= 0 ? b : -b);
    sum += best * w;
    if (trusting) {
      wsum += w;
      rsum += w * reliability(j);
    }
  });
  if (!trusting) return tangent(p, sum, d);
  const double trust = trustOf(wsum, rsum);
  if (trust < 0) return false;
  Vec3d field(0, 0, 0);
  if (!tangent(p, sum, field)) field = Vec3d(0, 0, 0);  // a swirl's average cancels: the fallback decides
  if (trust >= 1 && field.lengthSqr() > 0) {
    d = field;
    return true;
  }
  const Vec3d g = volume_.gradient(p);
  if (!(g.length() > 0)) return false;
  const Vec3d n = g / g.length();
  // The fallback's family nearest the way the hatch is heading. Where the
  // fallback leads that must be the hatch's own (its first direction for a
  // first hatch): a hatch that brings the field's other family onto a flat
  // face stops there, so a face's single hatches all run one way.
  const Vec3d first = fallbackDirection(n);
  const Vec3d own = second ? n.cross(first) : first, other = second ? first : n.cross(first);
  if (trust < 0.5 && std::abs(current.dot(own)) < std::abs(current.dot(other))) return false;
  double cosine;
  const Vec3d fb = crossfield::closestOfCross(current, first, n, &cosine);
  return tangent(p, field * trust + fb * (1.0 - trust), d);
}

bool HatchTracer::startDirection(size_t fly, bool second, Vec3d& d) const {
  const Vec3d p(swarm_.position[fly]);
  if (s_.useField) {
    const Vec3d own = second ? Vec3d(swarm_.d2[fly]) : Vec3d(swarm_.d1[fly]);
    if (s_.fallback.kind == HatchSettings::Fallback::Kind::None) return tangent(p, own, d);
    const Vec3d g = volume_.gradient(p);
    Vec3d field;
    if (!(g.length() > 0) || !tangent(p, own, field)) return false;
    const Vec3d n = g / g.length();
    Vec3d fb = fallbackDirection(n);
    if (second) fb = n.cross(fb);
    const double trust = std::max(0.0, fieldTrust(p));
    // The fallback also says which of the field's two families a first
    // hatch follows: the one nearest the fallback's first direction (a
    // second hatch the other). Curvature gives no order worth keeping on a
    // flat face, and the blur carries the edges' ρ a little way onto it,
    // where d1 is the direction across the edge: taking d1 there would
    // fringe every face with hatches across its own.
    double cosine;
    field = crossfield::closestOfCross(fb, field, n, &cosine);
    return tangent(p, field * trust + fb * (1.0 - trust), d);
  }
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
    case HatchSettings::Direction::Field: return fieldDirection(p, second, current, d);
    case HatchSettings::Direction::Preferred: return fixedDirection(p, second, d);
    default: return viewDirection(p, d);
  }
}

void HatchTracer::walk(Vec3d p, Vec3d d, bool second, int steps, double gradientFloor, const Vec3d& startNormal,
                       std::vector<Vec3d>& out) const {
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
    if (!insideData(q)) return;
    if (minTurnCosine_ >= -1) {
      const Vec3d g = volume_.gradient(q);
      const double gl = g.length();
      if (!(gl > 0) || g.dot(startNormal) < minTurnCosine_ * gl) return;
    }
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

HatchTracer::Snap HatchTracer::silhouettePoint(const Vec3d& p0, double reach, Vec3d& out, int& cutAxis) const {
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
    if (!insideData(q)) {
      // The surface runs out of the data here (a scan cut through the
      // object). Capped, it would turn onto the face of the data box at the
      // cut; where that face looks away from the eye the cut is the
      // outline. Elsewhere the clamped values beyond carry the surface on
      // and the walk goes on with them (a tube cut across still has its
      // sides' silhouettes out there).
      const int axis = exitAxis(p, q);
      if (s_.cutOutlines && axis >= 0 && sign > 0 && outwardNormal(q, axis).dot(s_.camera->toEye(p)) <= 0.0) {
        out = onPlane(p, q, axis);
        cutAxis = axis;
        return Snap::AtCut;
      }
    }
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

int HatchTracer::exitAxis(const Vec3d& inside, const Vec3d& outside) const {
  const Vec3d& e = volume_.windowExtent();
  int best = -1;
  double first = 2.0;
  for (int k = 0; k < 3; ++k) {
    const double bound = outside[k] < 0 ? 0.0 : outside[k] > e[k] ? e[k] : -1.0;
    if (bound < 0 || outside[k] == inside[k]) continue;
    const double t = (bound - inside[k]) / (outside[k] - inside[k]);
    if (t < first) {
      first = t;
      best = k;
    }
  }
  return best;
}

Vec3d HatchTracer::outwardNormal(const Vec3d& p, int axis) const {
  Vec3d c(0, 0, 0);
  c[axis] = p[axis] >= 0.5 * volume_.windowExtent()[axis] ? 1.0 : -1.0;
  return c;
}

Vec3d HatchTracer::onPlane(const Vec3d& inside, const Vec3d& outside, int axis) const {
  const double bound = outside[axis] < 0 ? 0.0 : volume_.windowExtent()[axis];
  const double t = (bound - inside[axis]) / (outside[axis] - inside[axis]);
  Vec3d p = inside + (outside - inside) * t;
  p[axis] = bound;
  return p;
}

HatchTracer::Hatch HatchTracer::traceAlongCut(const Vec3d& at, int axis) const {
  // The outline where a face of the data box cuts the surface: the curve
  // in the face's plane, stepped along n × c (c the face's outward normal)
  // and pulled back onto the surface within the plane, for as long as the
  // surface there faces the eye (beyond, the cut is behind the object).
  const Vec3d c = outwardNormal(at, axis);
  const double floor = kGradientFloor * volume_.gradient(at).length();
  Vec3d start;
  if (!pullToSurface(at, floor, start, axis)) return {};
  auto along = [&](const Vec3d& p, const Vec3d& heading, Vec3d& t) {
    const Vec3d g = volume_.gradient(p);
    if (!(g.length() > 0)) return false;
    const Vec3d n = g / -g.length();
    if (!(n.dot(s_.camera->toEye(p)) > 0.0)) return false;
    t = n.cross(c);
    const double l = t.length();
    if (!(l > 1e-6)) return false;
    t /= l;
    if (t.dot(heading) < 0) t = -t;
    return true;
  };
  Vec3d d;
  if (!along(start, Vec3d(0, 0, 0), d)) return {};
  auto walkCut = [&](Vec3d p, Vec3d heading, int steps, std::vector<Vec3d>& out) {
    for (int k = 0; k < steps; ++k) {
      Vec3d t;
      if (!along(p, heading, t)) return;
      Vec3d q = p + t * s_.length;
      if (!pullToSurface(q, floor, q, axis)) return;
      if (s_.domain && !s_.domain->contains(q)) return;
      out.push_back(q);
      heading = t;
      p = q;
    }
  };
  const int back = s_.segments / 2, forward = s_.segments - back;
  std::vector<Vec3d> fwd, bwd;
  walkCut(start, d, forward, fwd);
  walkCut(start, -d, back, bwd);
  if (fwd.empty() && bwd.empty()) return {};
  return assemble(start, fwd, bwd);
}

HatchTracer::Hatch HatchTracer::traceCut(size_t fly, double reach) const {
  // A fly within reach of a face of the data box that looks away from the
  // eye, the fly facing it: its piece is the cut outline there, if the
  // surface meets that face.
  const Vec3d p(swarm_.position[fly]);
  const Vec3d e = s_.camera->toEye(p);
  if (!(Vec3d(swarm_.normal[fly]).dot(e) > 0.0)) return {};
  const Vec3d& ext = volume_.windowExtent();
  int best = -1;
  double nearest = reach;
  for (int k = 0; k < 3; ++k) {
    const double d = std::min(p[k], ext[k] - p[k]);
    if (d <= nearest && outwardNormal(p, k).dot(e) <= 0.0) {
      nearest = d;
      best = k;
    }
  }
  if (best < 0) return {};
  Vec3d at = p;
  at[best] = p[best] >= 0.5 * ext[best] ? ext[best] : 0.0;
  return traceAlongCut(at, best);
}

HatchTracer::Hatch HatchTracer::trace(size_t fly, bool second) const {
  Vec3d d;
  if (!startDirection(fly, second, d)) return {};
  const Vec3d start(swarm_.position[fly]);
  if (s_.snapToSilhouette && s_.direction == HatchSettings::Direction::Silhouette) {
    // A fly farther than a few pieces from any silhouette draws nothing:
    // the pieces near it cover the line.
    Vec3d on, don;
    int cutAxis = -1;
    const Snap snap = silhouettePoint(start, 10.0 * s_.length * double(s_.segments), on, cutAxis);
    if (snap == Snap::OutOfReach) return {};
    if (snap == Snap::AtCut) {
      Hatch h = traceAlongCut(on, cutAxis);
      if (h.points.size() > size_t(s_.segments / 2)) return h;
      return {};
    }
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
  const int back = s_.segments / 2, forward = s_.segments - back;
  std::vector<Vec3d> fwd, bwd;
  const Vec3d g0 = volume_.gradient(start);
  const double floor = kGradientFloor * g0.length();
  const Vec3d n0 = g0.length() > 0 ? g0 / g0.length() : Vec3d(0, 0, 0);
  walk(start, d, second, forward, floor, n0, fwd);
  walk(start, -d, second, back, floor, n0, bwd);
  return assemble(start, fwd, bwd);
}

HatchTracer::Hatch HatchTracer::assemble(const Vec3d& start, const std::vector<Vec3d>& fwd,
                                         const std::vector<Vec3d>& bwd) const {
  Hatch h;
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
