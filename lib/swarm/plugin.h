// Behaviours change a swarm's state (thesis 3.2: init / step / done);
// visualisers turn a swarm into drawing primitives. Both are plugins,
// registered by name from their own file and built from their scene-file
// table, so adding one touches that file alone.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/params.h"
#include "drawing/drawing.h"
#include "swarm/swarm.h"

namespace vf {

class Volume;
class Camera;
class ComputeDevice;
enum class Backend;

// What a plugin is built with. `volume` is null when the registry is only
// documenting parameters (volumeflies list).
struct BuildContext {
  const Volume* volume = nullptr;
  bool documenting() const { return volume == nullptr; }
};

// What a behaviour runs with.
struct RunContext {
  const Volume& volume;
  uint64_t seed = 1;
  int threads = 1;
  uint64_t swarmIndex = 0;
  // Where per-particle kernels run unless a behaviour says otherwise: the
  // command's --backend and --device.
  Backend backend{};  // value 0: Backend::Auto
  std::string device{};
};

class Behaviour {
 public:
  virtual ~Behaviour() = default;
  virtual void init(Swarm&, RunContext&) {}
  virtual void step(Swarm&, RunContext&) = 0;
  virtual bool done() const = 0;
  // One line for the run summary ("58367 flies", "25 steps, energy ...").
  virtual std::string report() const { return ""; }
  // 0..1 for progress displays; behaviours that finish in one step keep 0.
  virtual double fractionDone() const { return 0.0; }
  // Named per-step series for quality reports (e.g. "energy").
  virtual std::map<std::string, std::vector<double>> series() const { return {}; }
};

class Visualiser {
 public:
  virtual ~Visualiser() = default;
  virtual void draw(const Swarm&, const Volume&, const Camera&, Layer& out) const = 0;
};

template <typename Base>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Base>(Params&, const BuildContext&)>;
  struct Entry {
    std::string name, description;
    Factory create;
  };
  static Registry& instance() {
    static Registry r;
    return r;
  }
  bool add(const std::string& name, const std::string& description, Factory f) {
    entries_[name] = {name, description, std::move(f)};
    return true;
  }
  const Entry* find(const std::string& name) const {
    auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& [k, v] : entries_) n.push_back(k);
    return n;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }

 private:
  std::map<std::string, Entry> entries_;
};

using BehaviourRegistry = Registry<Behaviour>;
using VisualiserRegistry = Registry<Visualiser>;

// Builds the named plugin from its table and checks no key went unread.
std::unique_ptr<Behaviour> makeBehaviour(const std::string& type, Params& p, const BuildContext& c);
std::unique_ptr<Visualiser> makeVisualiser(const std::string& type, Params& p, const BuildContext& c);

}  // namespace vf

#define VF_CONCAT_INNER(a, b) a##b
#define VF_CONCAT(a, b) VF_CONCAT_INNER(a, b)
// Registers Class (constructible from (Params&, const BuildContext&)).
#define VF_REGISTER_BEHAVIOUR(Class, name, description)                                  \
  static const bool VF_CONCAT(vfRegistered_, __LINE__) = ::vf::BehaviourRegistry::instance().add( \
      name, description, [](::vf::Params& p, const ::vf::BuildContext& c) {             \
        return std::unique_ptr<::vf::Behaviour>(new Class(p, c));                        \
      })
#define VF_REGISTER_VISUALISER(Class, name, description)                                 \
  static const bool VF_CONCAT(vfRegistered_, __LINE__) = ::vf::VisualiserRegistry::instance().add( \
      name, description, [](::vf::Params& p, const ::vf::BuildContext& c) {             \
        return std::unique_ptr<::vf::Visualiser>(new Class(p, c));                       \
      })
