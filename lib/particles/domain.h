// Where a swarm's flies may live: its [swarm.region] and the [[clip]]
// planes that cut it, as tests on patient-space points (LPS mm). The runner
// keeps every fly inside after each behaviour step (scene/runner.cpp), the
// near-field visibility walk stops where the domain ends, and the tracers
// of the line styles stop there too, so a swarm neither draws nor hides
// outside it.
#pragma once
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "particles/swarm.h"

namespace vf {

class Volume;
class LabelDistance;

// An axis-aligned box in window units; empty when lo exceeds hi on an axis.
struct WindowBox {
  Vec3d lo{0.0}, hi{0.0};
  bool empty() const { return !(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2]); }
  double volume() const { return empty() ? 0.0 : (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]); }
  WindowBox intersect(const WindowBox& o) const;
  bool contains(const WindowBox& o) const;
};

class FlyDomain {
 public:
  class Part {
   public:
    virtual ~Part() = default;
    virtual bool contains(const Vec3d& lps) const = 0;
    // A box holding every point of `within` this part contains, in the
    // window `d` maps to patient space; `within` itself when the part
    // cannot bound it (a complement).
    virtual WindowBox bounds(const FlyDomain& d, const WindowBox& within) const { return within; }
    // True only when no point within radiusMm of lps is in the part (false
    // when it cannot tell cheaply).
    virtual bool excludesBall(const Vec3d& lps, double radiusMm) const { return false; }
  };

  FlyDomain() = default;
  // Window coordinates of `frame` are what flies carry.
  explicit FlyDomain(const Volume& frame);

  void add(std::shared_ptr<const Part> part) { parts_.push_back(std::move(part)); }
  bool empty() const { return parts_.empty(); }
  Vec3d toPatient(const Vec3d& window) const { return a_ * window + b_; }
  Vec3d toWindow(const Vec3d& lps) const { return aInverse_ * (lps - b_); }
  // The linear parts of toPatient and toWindow.
  const Mat3d& toPatientLinear() const { return a_; }
  const Mat3d& toWindowLinear() const { return aInverse_; }
  bool contains(const Vec3d& window) const;
  // A window box no point of the domain lies outside: the data box
  // [0, extent] narrowed by each part in turn (region, then clips). Every
  // point with contains() true is in it; it may hold points outside.
  WindowBox windowBounds(const Vec3d& extent) const;
  // True only when no point within `radius` (window units) of `window` is
  // inside: a fly that cannot move that far is sure to be removed, so a
  // locating behaviour may skip it (InitIsoBruteforce).
  bool excludesBall(const Vec3d& window, double radius) const;
  // From `from` along `dir` (window units), how far the domain holds, tested
  // every `step` up to `length`; `length` when it holds all the way.
  double reach(const Vec3d& from, const Vec3d& dir, double length, double step) const;

 private:
  Mat3d a_ = Mat3d::identity(), aInverse_ = Mat3d::identity();
  Vec3d b_{0.0};
  double stretch_ = 1.0;  // the most a window length grows to in patient mm (a_'s largest singular value)
  std::vector<std::shared_ptr<const Part>> parts_;
};

// Keeps a swarm's flies inside `d`. With `before` (positions and normals
// before the step, same flies in the same order), a fly the step moved out
// goes back to where it was; otherwise (or when it was outside before too)
// it is removed. Returns the flies removed.
size_t keepInside(Swarm& swarm, const FlyDomain& d, const std::vector<Vec3f>* before = nullptr,
                  const std::vector<Vec3f>* beforeNormals = nullptr);

// A box or sphere in patient mm, grown by margin; `inside` false keeps the
// complement.
std::shared_ptr<const FlyDomain::Part> boxPart(const Vec3d& lo, const Vec3d& hi, double marginMm, bool inside);
std::shared_ptr<const FlyDomain::Part> spherePart(const Vec3d& centre, double radiusMm, double marginMm, bool inside);
// Points within marginMm of a label set (LabelDistance <= margin).
std::shared_ptr<const FlyDomain::Part> labelPart(std::shared_ptr<const LabelDistance> distance, double marginMm,
                                                 bool inside);
// A cutaway: removes the points on the positive side of every plane
// through `point` with these unit normals.
std::shared_ptr<const FlyDomain::Part> clipPart(const Vec3d& point, const std::vector<Vec3d>& normals);

}  // namespace vf
