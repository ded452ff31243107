#include "behaviours/behaviour.h"

namespace vf {

// A function-local static, so registrations from other translation units
// during static initialisation always find the registry constructed. It is
// filled only then and read-only afterwards: an immutable table of plugin
// constructors, which every Session may share.
BehaviourRegistry& behaviourRegistry() {
  static BehaviourRegistry r("behaviour");
  return r;
}

}  // namespace vf
