// The shading rules of the stipple visualisers (thesis 5.2), as plain
// functions so the tests can check each equation on its own.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/colour.h"

namespace vf {

// Eqs 5.6-5.8: the size factor f(L) = (√3/(2π)·(1 − L))^c. With c = ½ and
// S_max = σ′ the dots of a hexagonal lattice leave exactly the fraction L of
// the paper white.
inline double scaledStippleFactor(double light, double power) {
  const double x = std::sqrt(3.0) / (2.0 * M_PI) * (1.0 - std::clamp(light, 0.0, 1.0));
  return std::pow(x, power);
}

// Eq 5.9: a fly with random value v is drawn when v > f(L) = L^c, so the
// fraction of flies drawn is 1 − L^c and, for c = 1, the tone follows L.
inline bool densityStippleKeeps(double random, double light, double power) {
  return random > std::pow(std::clamp(light, 0.0, 1.0), power);
}

// Ink shading: the ink colour mixed towards the paper as the light rises, so
// a fully lit dot vanishes into the page and an unlit one is pure ink.
inline Colour inkTone(const Colour& ink, const Colour& paper, double light) {
  const double l = std::clamp(light, 0.0, 1.0);
  return {ink.r + (paper.r - ink.r) * l, ink.g + (paper.g - ink.g) * l, ink.b + (paper.b - ink.b) * l, ink.a};
}

// Diffuse shading: the ink colour darkened by the light, as a lit surface.
inline Colour diffuseTone(const Colour& ink, double light) {
  const double l = std::clamp(light, 0.0, 1.0);
  return {ink.r * l, ink.g * l, ink.b * l, ink.a};
}

// Dots smaller than this (points; 0.35 µm across) are not written: nobody
// can see them, and a lean file keeps only what prints.
constexpr double kMinDotRadius = 0.001;

// The print floor for a dot of radius r (points) on a page whose smallest
// dot is `minDot` across: r itself when it is at least that, else a dot of
// the floor's size for a fraction (2r / minDot)² of the flies, so the ink,
// on average, stays that of the dots it replaces — fewer, larger dots, as a
// stippler does where the pen cannot go finer. Which flies keep theirs is
// decided by a value derived from the fly's own random one (fixed per fly,
// and nearly independent of it, so a density rule on that value and this
// choice do not compound).
struct FlooredDot {
  double radius;
  bool keep;
};
inline FlooredDot printFloor(double r, double minDot, float random) {
  const double floor = 0.5 * minDot;
  if (!(r < floor)) return {r, true};
  const double keep = (r / floor) * (r / floor);
  // fmod(x, 1) to the bit (x - trunc(x) is exact), without fmod's loop.
  const double x = double(random) * 4099.0, u = x - std::trunc(x);
  return {floor, u < keep};
}

}  // namespace vf
