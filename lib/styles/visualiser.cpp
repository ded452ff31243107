#include "styles/visualiser.h"

namespace vf {

// Function-local static: see behaviourRegistry().
VisualiserRegistry& visualiserRegistry() {
  static VisualiserRegistry r("visualiser");
  return r;
}

}  // namespace vf
