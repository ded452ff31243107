// Behaviours change a swarm's flies (thesis 3.2: init / step / done). Each is
// a plugin in lib/behaviours/<name>.cpp, registered by name with
// VF_REGISTER_BEHAVIOUR and built from its [[swarm.script]] table when the
// scene is parsed, so a misspelt key fails before any volume loads.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "core/limits.h"
#include "core/session.h"
#include "core/registry.h"
#include "particles/domain.h"
#include "particles/swarm.h"

namespace vf {

class Volume;
enum class Backend;

// What a behaviour runs with: the session's shared resources (devices, blur
// caches, limits, interruption) and the run's settings.
struct RunContext {
  Session& session;
  const Volume& volume;
  uint64_t seed = 1;
  int threads = 1;
  uint64_t swarmIndex = 0;
  // Where per-particle kernels run unless a behaviour says otherwise: the
  // command's --backend and --device.
  Backend backend{};  // value 0: Backend::Auto
  std::string device{};
  // Page millimetres one window unit spans in the scene's first view, at the
  // look-at point (Camera::scale() · 25.4/72; perspective: at the target's
  // depth, so nearer parts of the surface come out coarser). The runner sets
  // it; 0 = no view (benchmarks, behaviours run on their own). Behaviours
  // see this one number, never the camera, so the flies stay a function of
  // the volume and this scale.
  double pageMmPerUnit = 0.0;
  // The window box the runner keeps this swarm's flies in: the bounds of
  // its region and clips (FlyDomain::windowBounds), removing every fly
  // outside after each step. Unset: the whole window. A locating behaviour
  // may skip work that can only make flies outside it, as long as every
  // fly inside comes out as it would without it (InitIsoBruteforce).
  std::optional<WindowBox> within{};
  // That region and clips (null: none). A locating behaviour may skip a fly
  // that FlyDomain::excludesBall shows cannot end up inside.
  const FlyDomain* domain = nullptr;

  // `mm` on the page in window units; `what` ("file:line: swarm ...: 'step_mm'")
  // leads the error when there is no view to measure the page by.
  double windowFromPageMm(double mm, const std::string& what) const {
    if (!(pageMmPerUnit > 0.0))
      badInput(what + " is a length on the page, but this run has no view to measure the page by (a benchmark or "
                      "a bare behaviour): give the window-unit form instead");
    return mm / pageMmPerUnit;
  }
};

// The checks every page-mm twin `key`_mm of a window length `key` gets:
// positive when given, never with `key`. Returns what windowFromPageMm's
// error names ("file:line: swarm ...: 'key_mm'").
inline std::string checkPageLength(Params& p, const std::string& key, double mm) {
  const std::string pageKey = key + "_mm";
  if (p.has(key) && p.has(pageKey))
    p.fail(pageKey, "give '" + key + "' (window units) or '" + pageKey + "' (page mm), not both");
  if (p.has(pageKey) && !(mm > 0))
    p.fail(pageKey, "'" + pageKey + "' must be positive, got " + formatNumber(mm));
  return p.site(pageKey) + ": '" + pageKey + "'";
}

class Behaviour {
 public:
  virtual ~Behaviour() = default;
  // Checks and resolves what depends on the volume (iso-values against its
  // range, lattice sizes). Called for every plugin of a scene once the volume
  // is loaded and before any script runs, so a bad value in the last swarm
  // fails before the first one spends minutes. `limits` are the session's,
  // for behaviours that can tell early what they would allocate.
  virtual void prepare(const Volume&, const ResourceLimits&) {}
  // prepare() for a swarm whose flies are kept in `within` (what
  // RunContext::within will be), so a behaviour whose work follows that box
  // checks its limits for the box alone. Others ignore it.
  virtual void prepareWithin(const Volume& v, const ResourceLimits& limits, const WindowBox& within) {
    prepare(v, limits);
  }
  virtual void init(Swarm&, RunContext&) {}
  virtual void step(Swarm&, RunContext&) = 0;
  virtual bool done() const = 0;
  // One line for the run summary ("58367 flies", "25 steps, energy ...").
  virtual std::string report() const { return ""; }
  // 0..1 for progress displays; behaviours that finish in one step keep 0.
  virtual double fractionDone() const { return 0.0; }
  // True for behaviours that only move flies along the surface (the
  // redistributions): a fly one pushes out of its swarm's region or clip
  // goes back to where it was. The other behaviours' flies outside are
  // removed (scene/runner.cpp).
  virtual bool movesAlongSurface() const { return false; }
  // The per-fly fields this step reads and those it fills, as its table set
  // them: the scene checks every script against them before any work.
  virtual std::vector<FieldNeed> needs() const { return {}; }
  virtual std::vector<std::string> fills() const { return {}; }
  // True when the step may remove flies, which drops their links
  // (Swarm::compact), so a later step needing "link" must link again.
  virtual bool removesFlies() const { return false; }
  // Named per-step series for quality reports (e.g. "energy").
  virtual std::map<std::string, std::vector<double>> series() const { return {}; }
};

using BehaviourRegistry = Registry<Behaviour>;
BehaviourRegistry& behaviourRegistry();

inline std::unique_ptr<Behaviour> makeBehaviour(const std::string& type, Params& p, const BuildContext& c = {}) {
  return behaviourRegistry().make(type, p, c);
}

}  // namespace vf

// Registers Class (constructible from (Params&, const BuildContext&)).
#define VF_REGISTER_BEHAVIOUR(Class, name, description)                                          \
  static const bool VF_CONCAT(vfRegistered_, __LINE__) = ::vf::behaviourRegistry().add(          \
      name, description, [](::vf::Params& p, const ::vf::BuildContext& c) {                      \
        return std::unique_ptr<::vf::Behaviour>(new Class(p, c));                                \
      })
