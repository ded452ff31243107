// Dots as zero-length strokes with round caps, batched (issue 22 §2). A
// circle is four Béziers that Cairo prints and compresses for every dot
// (PDF took 25× the SVG's time); a zero-length subpath with a round cap is
// a dot in Cairo, PDF, SVG and every viewer tried (docs/drawing.md), and
// dots of one width stroke as one path. Both writers batch the same way,
// so SVG, PDF and PNG show the same dots.
//
// Within a maximal run of consecutive dots of one opaque colour, the dots
// of one size class form batches of up to kDotsPerPath, in the order of
// their first dot: the union of same-coloured opaque dots does not depend on their
// order. A translucent dot is a batch of its own (in one path, overlaps
// would not build up). Size classes are 1 % apart in diameter, so a dot is
// drawn within 0.5 % of its size.
#pragma once
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include "styles/drawing.h"

namespace vf {

struct DotBatch {
  float diameter = 0;          // points
  Colour colour;
  std::vector<uint32_t> dots;  // mark indices, in paint order
};

// At most this many dots in one path: Cairo's PDF output slows down on
// longer ones (72,000 dots of one size took 0.31 s as one path, 0.14 s in
// paths of 500-2,000), and SVG editors handle shorter paths better too.
constexpr size_t kDotsPerPath = 1024;

// The diameter a dot of `radius` is drawn at: its size class's.
inline float dotDiameter(float radius) {
  if (!(radius > 0)) return 0.0f;
  const double step = std::log(1.01);
  return float(std::exp(std::round(std::log(2.0 * double(radius)) / step) * step));
}

// Calls dots(batch) for each batch of the dot run starting at `i` (which
// must be a dot) and returns the index after the run.
template <class OnBatch>
size_t forEachDotBatch(const MarkList& ml, size_t i, size_t end, OnBatch&& onBatch) {
  const Mark& first = ml.marks[i];
  auto same = [&](const Mark& m) {
    return m.kind == Mark::Kind::Dot && m.colour.r == first.colour.r && m.colour.g == first.colour.g &&
           m.colour.b == first.colour.b && m.colour.a == first.colour.a;
  };
  if (!(first.colour.a >= 1.0)) {
    onBatch(DotBatch{dotDiameter(first.size), first.colour, {uint32_t(i)}});
    return i + 1;
  }
  size_t j = i;
  while (j < end && same(ml.marks[j])) ++j;
  std::vector<DotBatch> batches;
  std::map<float, size_t> byDiameter;
  for (size_t k = i; k < j; ++k) {
    const float dia = dotDiameter(ml.marks[k].size);
    if (!(dia > 0)) continue;
    auto it = byDiameter.find(dia);
    // A full batch is closed and the size starts a new one.
    if (it == byDiameter.end() || batches[it->second].dots.size() >= kDotsPerPath) {
      byDiameter[dia] = batches.size();
      batches.push_back(DotBatch{dia, first.colour, {}});
      it = byDiameter.find(dia);
    }
    batches[it->second].dots.push_back(uint32_t(k));
  }
  for (const DotBatch& b : batches) onBatch(b);
  return j;
}

}  // namespace vf
