// A swarm: a set of flies (particles) stored as structure-of-arrays so the
// per-particle kernels stream through contiguous memory. Only per-fly state
// lives here; how a swarm is drawn (colour, order, filter, depth test) is the
// scene's swarm description, and what a view sees of it (visibility) is a
// per-view result, so the same flies can be drawn in several views.
//
// Every fly has a position, a normal and a random value. Everything else is
// an optional field, empty until a behaviour fills it: the list below is the
// one place a new field is declared (type, name, the behaviour that fills
// it, the value a fly added later starts with), and clear, reserve, add,
// compact, copies and the PLY writer all go through it.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace vf {

using LinkPair = std::array<int32_t, 2>;

// A per-fly field a plugin reads, and who reads it for messages
// ("SmoothField", "hatching along the field"): checked against the script
// when the scene is read, before any volume loads (scene/scene.cpp).
struct FieldNeed {
  std::string field, neededBy;
};

// X(type, member, "name", "filled by", default value)
#define VF_SWARM_FIELDS(X)                                                                \
  X(Vec3f, k1, "k1", "Curvature", Vec3f(0.0f))        /* first principal direction */   \
  X(Vec3f, k2, "k2", "Curvature", Vec3f(0.0f))        /* second principal direction */  \
  X(float, kappa1, "kappa1", "Curvature", 0.0f)       /* κ1 ≥ κ2, 1/window unit */      \
  X(float, kappa2, "kappa2", "Curvature", 0.0f)                                         \
  X(float, rho, "rho", "Curvature", 0.0f)             /* field reliability, eq 5.11 */  \
  X(Vec3f, d1, "d1", "SmoothField", Vec3f(0.0f))      /* the cross-field's directions */\
  X(Vec3f, d2, "d2", "SmoothField", Vec3f(0.0f))                                        \
  X(LinkPair, link, "link", "LinkHatches", (LinkPair{-1, -1}))  /* hatch neighbours */

// One optional per-fly field: unfilled, or one value per fly (filled even
// when the swarm has no flies, so a behaviour that ran on an empty swarm
// still counts as having run).
template <typename T>
struct SwarmField {
  std::vector<T> values;
  bool on = false;
  bool filled() const { return on || !values.empty(); }
  T& operator[](size_t i) { return values[i]; }
  const T& operator[](size_t i) const { return values[i]; }
};

struct Swarm {
  std::string name;
  std::vector<Vec3f> position;  // window coordinates
  std::vector<Vec3f> normal;    // unit, -gradient direction
  std::vector<float> random;    // fixed per-fly value in [0,1) (stipple thresholds etc.)

#define VF_DECLARE_FIELD(T, member, name, by, def) SwarmField<T> member;
  VF_SWARM_FIELDS(VF_DECLARE_FIELD)
#undef VF_DECLARE_FIELD

  // The sampling step Δx and normalised iso-value of the behaviour that
  // located the surface: later behaviours derive their defaults from these.
  double locationStep = 0.0;
  double isoNormalised = -1.0;
  // The same as the scene gave it and what it came to on this volume
  // ("otsu:1 = 28.5 raw (...)", "50% = 127.5 raw"), for summaries.
  std::string isoName;

  size_t size() const { return position.size(); }
  void clear();
  void reserve(size_t n);
  // Appends a fly; random is its per-fly value. Filled fields get their default.
  void add(const Vec3f& p, const Vec3f& n, float random);
  // Keeps flies where keep[i] != 0, preserving order. Links index flies, so
  // they are dropped (a linking behaviour must run again).
  void compact(const std::vector<uint8_t>& keep);

  // Sets the field to `value` for every fly (how a behaviour starts filling it).
  template <typename T>
  void fill(SwarmField<T>& f, const T& value) {
    f.values.assign(size(), value);
    f.on = true;
  }
  // Throws BadInput naming the behaviour that fills `fieldName` when the
  // field is empty: "swarm "bone": SmoothField needs k1, which Curvature
  // fills; add a Curvature step before it".
  void require(const std::string& fieldName, const std::string& neededBy) const;
  // Names of the filled fields, in list order.
  std::vector<std::string> filledFields() const;
  // The behaviour that fills the field called `name` ("" for no such field).
  static std::string filledBy(const std::string& name);

  // Calls f(name, filledBy, field) for every optional field.
  template <typename F>
  void forEachField(F&& f) {
#define VF_VISIT_FIELD(T, member, name, by, def) f(name, by, member);
    VF_SWARM_FIELDS(VF_VISIT_FIELD)
#undef VF_VISIT_FIELD
  }
  template <typename F>
  void forEachField(F&& f) const {
#define VF_VISIT_FIELD(T, member, name, by, def) f(name, by, member);
    VF_SWARM_FIELDS(VF_VISIT_FIELD)
#undef VF_VISIT_FIELD
  }
};

}  // namespace vf
