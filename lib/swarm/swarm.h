// A swarm: a set of flies (particles) stored as structure-of-arrays so the
// per-particle kernels stream through contiguous memory, plus what the user
// sets per swarm in the thesis's Swarm pane (B.1): colour, draw order, the
// visualiser, and the hidden-surface filter and depth-test toggles.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <openvdb/math/Vec3.h>

namespace vf {

using Vec3f = openvdb::math::Vec3s;

struct Colour {
  double r = 0, g = 0, b = 0, a = 1;
  // "#rrggbb", "#rrggbbaa" or a few names (black, white, red, ...).
  static bool parse(const std::string& text, Colour& out);
};

struct Swarm {
  std::string name;
  // Per-fly state (all arrays have size()).
  std::vector<Vec3f> position;  // window coordinates
  std::vector<Vec3f> normal;    // unit, -gradient direction
  std::vector<float> random;    // fixed per-fly value in [0,1) (stipple thresholds etc.)
  std::vector<uint8_t> visible;
  // Room for later behaviours: direction field, curvature, hatch links.
  std::vector<Vec3f> direction;
  std::vector<std::array<float, 2>> curvature;
  std::vector<std::array<int32_t, 2>> link;

  Colour colour;
  int drawOrder = 0;
  bool filterHidden = false;  // cone-splat hidden-surface removal (thesis 5.1)
  bool depthTest = true;
  // The sampling step Δx and normalised iso-value of the behaviour that
  // located the surface: later behaviours derive their defaults from these.
  double locationStep = 0.0;
  double isoNormalised = -1.0;

  size_t size() const { return position.size(); }
  void clear();
  void reserve(size_t n);
  // Appends a fly; random is its per-fly value, visible defaults to true.
  void add(const Vec3f& p, const Vec3f& n, float random);
  // Keeps flies where keep[i] != 0, preserving order.
  void compact(const std::vector<uint8_t>& keep);
};

}  // namespace vf
