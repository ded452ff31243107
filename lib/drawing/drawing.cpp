#include "drawing/drawing.h"

namespace vf {

size_t Drawing::dotCount() const {
  size_t n = 0;
  for (const auto& l : layers) n += l.dots.size();
  return n;
}

}  // namespace vf
