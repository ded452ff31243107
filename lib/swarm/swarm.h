// A swarm: a set of flies (particles) stored as structure-of-arrays so the
// per-particle kernels stream through contiguous memory. Only per-fly state
// lives here; how a swarm is drawn (colour, order, filter, depth test) is the
// scene's swarm description, and what a view sees of it (visibility) is a
// per-view result, so the same flies can be drawn in several views.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <openvdb/math/Vec3.h>

namespace vf {

using Vec3f = openvdb::math::Vec3s;

struct Swarm {
  std::string name;
  // Per-fly state (all arrays have size()).
  std::vector<Vec3f> position;  // window coordinates
  std::vector<Vec3f> normal;    // unit, -gradient direction
  std::vector<float> random;    // fixed per-fly value in [0,1) (stipple thresholds etc.)
  // Room for later behaviours: direction field, curvature, hatch links.
  std::vector<Vec3f> direction;
  std::vector<std::array<float, 2>> curvature;
  std::vector<std::array<int32_t, 2>> link;

  // The sampling step Δx and normalised iso-value of the behaviour that
  // located the surface: later behaviours derive their defaults from these.
  double locationStep = 0.0;
  double isoNormalised = -1.0;

  size_t size() const { return position.size(); }
  void clear();
  void reserve(size_t n);
  // Appends a fly; random is its per-fly value.
  void add(const Vec3f& p, const Vec3f& n, float random);
  // Keeps flies where keep[i] != 0, preserving order.
  void compact(const std::vector<uint8_t>& keep);
};

}  // namespace vf
