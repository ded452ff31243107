// The end of a Jacobi step shared by DistributeFloaters and DistributeLinks:
// a fly's tangent-plane move, limited, kept in the window and reprojected
// onto the iso-surface (thesis eqs. 4.5, 4.6). surface_moves.h holds the
// moves themselves; this is the order both steps apply them in.
#pragma once
#include "particles/surface_moves.h"
#include "volume/volume.h"

namespace vf {

// The gradient direction at a fly for its tangent plane: its normal from
// the last step (−n, which needs no new samples), or a fresh gradient when
// it has none yet.
inline Vec3d stepGradient(const Volume& vol, const Vec3d& p, const Vec3d& normal) {
  return normal.lengthSqr() > 0.0 ? -normal : vol.surfaceGradient(p);
}

// Moves the fly at p by `move` (already in its tangent plane) at most
// s.maxStep, back onto the surface (s.iso, s.damping, s.reprojections:
// FloaterSettings and DistributeLinksSettings name them alike); writes its
// new position and normal (the old gradient's when the new one vanishes) and
// returns how far it went.
template <class Settings>
double moveOnSurface(const Volume& vol, const Settings& s, const Vec3d& p, const Vec3d& g, Vec3d move, Vec3f& newPos,
                     Vec3f& newNormal) {
  const double len = move.length();
  if (len > s.maxStep) move *= s.maxStep / len;
  Vec3d q = clampToWindow(p + move, vol.windowExtent());
  const Vec3d gq = reproject(vol, q, s.iso, s.damping, s.reprojections, s.maxStep);
  newPos = Vec3f(q);
  newNormal = Vec3f(normalFromGradient(gq, g.length() > 0 ? -g / g.length() : Vec3d(0, 0, 1)));
  return (q - p).length();
}

}  // namespace vf
