// Backend-free drawing primitives: what visualisers produce and writers
// consume. Units are page points (1/72 inch), y down.
//
// A visualiser writes its swarm's marks into a MarkList, each with the depth
// of what it depicts. Composition (output/compose.h) then merges the swarms'
// lists into one Drawing whose marks are in paint order — dots, strokes and
// fills interleaved as depth demands, never "all dots, then all strokes" —
// and every mark remembers the layer (swarm) it came from, so writers can
// group them.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/colour.h"
#include "core/page.h"

namespace vf {

using PagePoint = std::array<float, 2>;

// The fly a mark stands for, when it stands for one: a stipple's fly, a
// hatch's seed. Turntables follow marks from frame to frame by it; no
// writer reads it.
constexpr uint32_t kNoFly = ~0u;

struct Mark {
  enum class Kind : uint8_t { Dot, Stroke, Fill };
  Kind kind = Kind::Dot;
  uint16_t layer = 0;       // index into Drawing::layers (set by composition)
  uint32_t first = 0;       // first point in the list's `points`
  uint32_t count = 0;       // a dot has one point, its centre
  float size = 0;           // dot radius or stroke width, points
  float depth = 0;          // along the view direction, larger = farther
  Colour colour;
  uint32_t fly = kNoFly;
};

// Marks in the order they were added, with their points in one array.
struct MarkList {
  std::vector<Mark> marks;
  std::vector<PagePoint> points;

  void dot(float x, float y, float radius, const Colour& c, float depth, uint32_t fly = kNoFly);
  // Polylines need two points or more, polygons three; shorter ones are dropped.
  void stroke(const std::vector<PagePoint>& pts, float width, const Colour& c, float depth, uint32_t fly = kNoFly);
  void fill(const std::vector<PagePoint>& pts, const Colour& c, float depth);
  // Appends m (with its points from `from`) unchanged but for its layer.
  void append(const Mark& m, const MarkList& from, uint16_t layer);
  // Appends every mark of `from`, with its points, unchanged.
  void append(const MarkList& from);
  void reserve(size_t marks, size_t points);

  size_t size() const { return marks.size(); }
  bool empty() const { return marks.empty(); }
  const PagePoint& point(const Mark& m, size_t k = 0) const { return points[m.first + k]; }
  size_t count(Mark::Kind k) const;
};

struct Layer {
  std::string name;  // the swarm's name; SVG layer label
};

// Text on the page (annotations): `at` is the baseline's start, middle or
// end as `anchor` says; `size` the font size, points. Written as editable
// text in SVG and with the same font by Cairo (kAnnotationFont).
struct TextMark {
  enum class Anchor : uint8_t { Start, Middle, End };
  PagePoint at{0, 0};
  float size = 8;
  std::string text;
  Anchor anchor = Anchor::Start;
  Colour colour{0.1, 0.1, 0.1, 1};
};
constexpr const char* kAnnotationFont = "DejaVu Sans";

// One annotation (the scale bar, the legend, a label): its marks and text,
// in page coordinates, drawn over the swarms in an "annotations" layer, as
// a group named `id` that scripts can find.
struct AnnotationGroup {
  std::string id;
  MarkList marks;
  std::vector<TextMark> texts;
};

struct Drawing {
  double width = 425.2, height = 425.2;  // points (150 mm)
  Colour background{1, 1, 1, 1};         // alpha 0: transparent
  PageBox clip{0, 0, 425.2, 425.2};      // the printable area inside the margins
  std::vector<Layer> layers;
  MarkList marks;  // paint order
  std::vector<AnnotationGroup> annotations;  // over the marks, in this order

  // A maximal run of consecutive marks of one layer: what SVG and PDF group.
  struct Run { uint16_t layer; size_t begin, end; };
  std::vector<Run> runs() const;
  size_t dotCount() const { return marks.count(Mark::Kind::Dot); }
  size_t markCount() const { return marks.size(); }
};

}  // namespace vf
