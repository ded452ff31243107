#include "swarm/plugin.h"

#include "core/error.h"

namespace vf {

namespace {
template <typename Base>
std::unique_ptr<Base> make(const Registry<Base>& reg, const char* kind, const std::string& type,
                           Params& p, const BuildContext& c) {
  const auto* e = reg.find(type);
  if (!e) {
    std::string known;
    for (const auto& n : reg.names()) known += (known.empty() ? "" : ", ") + n;
    p.fail("type", std::string("unknown ") + kind + " '" + type + "' (known: " + known + ")");
  }
  auto plugin = e->create(p, c);
  p.checkAllUsed();
  return plugin;
}
}  // namespace

std::unique_ptr<Behaviour> makeBehaviour(const std::string& type, Params& p, const BuildContext& c) {
  return make(BehaviourRegistry::instance(), "behaviour", type, p, c);
}
std::unique_ptr<Visualiser> makeVisualiser(const std::string& type, Params& p, const BuildContext& c) {
  return make(VisualiserRegistry::instance(), "visualiser", type, p, c);
}

}  // namespace vf
