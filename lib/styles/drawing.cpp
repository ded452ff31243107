#include "styles/drawing.h"

namespace vf {

namespace {

// Appends a mark of `kind` with its points, which it indexes where they
// land in the list's one point array.
void addMark(MarkList& list, Mark::Kind kind, const PagePoint* pts, size_t n, float size, const Colour& c,
             float depth, uint32_t fly = kNoFly) {
  Mark m;
  m.kind = kind;
  m.first = uint32_t(list.points.size());
  m.count = uint32_t(n);
  m.size = size;
  m.depth = depth;
  m.colour = c;
  m.fly = fly;
  list.points.insert(list.points.end(), pts, pts + n);
  list.marks.push_back(m);
}

}  // namespace

void MarkList::dot(float x, float y, float radius, const Colour& c, float depth, uint32_t fly) {
  const PagePoint centre{x, y};
  addMark(*this, Mark::Kind::Dot, &centre, 1, radius, c, depth, fly);
}

void MarkList::stroke(const std::vector<PagePoint>& pts, float width, const Colour& c, float depth, uint32_t fly) {
  if (pts.size() >= 2) addMark(*this, Mark::Kind::Stroke, pts.data(), pts.size(), width, c, depth, fly);
}

// A fill has no size: it keeps Mark's default.
void MarkList::fill(const std::vector<PagePoint>& pts, const Colour& c, float depth) {
  if (pts.size() >= 3) addMark(*this, Mark::Kind::Fill, pts.data(), pts.size(), Mark{}.size, c, depth);
}

void MarkList::append(const Mark& m, const MarkList& from, uint16_t layer) {
  Mark copy = m;
  copy.layer = layer;
  copy.first = uint32_t(points.size());
  points.insert(points.end(), from.points.begin() + m.first, from.points.begin() + m.first + m.count);
  marks.push_back(copy);
}

void MarkList::append(const MarkList& from) {
  const uint32_t shift = uint32_t(points.size());
  points.insert(points.end(), from.points.begin(), from.points.end());
  const size_t at = marks.size();
  marks.insert(marks.end(), from.marks.begin(), from.marks.end());
  for (size_t i = at; i < marks.size(); ++i) marks[i].first += shift;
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
