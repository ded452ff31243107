#include "drawing/drawing.h"

namespace vf {

void MarkList::dot(float x, float y, float radius, const Colour& c, float depth) {
  Mark m;
  m.kind = Mark::Kind::Dot;
  m.first = uint32_t(points.size());
  m.count = 1;
  m.size = radius;
  m.depth = depth;
  m.colour = c;
  points.push_back({x, y});
  marks.push_back(m);
}

void MarkList::stroke(const std::vector<PagePoint>& pts, float width, const Colour& c, float depth) {
  if (pts.size() < 2) return;
  Mark m;
  m.kind = Mark::Kind::Stroke;
  m.first = uint32_t(points.size());
  m.count = uint32_t(pts.size());
  m.size = width;
  m.depth = depth;
  m.colour = c;
  points.insert(points.end(), pts.begin(), pts.end());
  marks.push_back(m);
}

void MarkList::fill(const std::vector<PagePoint>& pts, const Colour& c, float depth) {
  if (pts.size() < 3) return;
  Mark m;
  m.kind = Mark::Kind::Fill;
  m.first = uint32_t(points.size());
  m.count = uint32_t(pts.size());
  m.depth = depth;
  m.colour = c;
  points.insert(points.end(), pts.begin(), pts.end());
  marks.push_back(m);
}

void MarkList::append(const Mark& m, const MarkList& from, uint16_t layer) {
  Mark copy = m;
  copy.layer = layer;
  copy.first = uint32_t(points.size());
  points.insert(points.end(), from.points.begin() + m.first, from.points.begin() + m.first + m.count);
  marks.push_back(copy);
}

void MarkList::reserve(size_t m, size_t p) {
  marks.reserve(m);
  points.reserve(p);
}

size_t MarkList::count(Mark::Kind k) const {
  size_t n = 0;
  for (const auto& m : marks) n += m.kind == k;
  return n;
}

std::vector<Drawing::Run> Drawing::runs() const {
  std::vector<Run> out;
  for (size_t i = 0; i < marks.marks.size(); ++i) {
    const uint16_t l = marks.marks[i].layer;
    if (out.empty() || out.back().layer != l) out.push_back({l, i, i});
    out.back().end = i + 1;
  }
  return out;
}

}  // namespace vf
