#include "behaviours/behaviour.h"

namespace vf {

// A function-local static, so registrations from other translation units
// during static initialisation always find the registry constructed.
BehaviourRegistry& behaviourRegistry() {
  static BehaviourRegistry r("behaviour");
  return r;
}

}  // namespace vf
