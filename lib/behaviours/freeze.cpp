// Freeze (thesis A.1.2): the do-nothing behaviour that ends a swarm's script
// while keeping its flies as they are.
#include "behaviours/behaviour.h"

namespace vf {
namespace {

class Freeze : public Behaviour {
 public:
  Freeze(Params&, const BuildContext&) {}
  void step(Swarm&, RunContext&) override {}
  bool done() const override { return true; }
};

}  // namespace

VF_REGISTER_BEHAVIOUR(Freeze, "Freeze", "does nothing: keeps the flies as they are (A.1.2)");

}  // namespace vf
