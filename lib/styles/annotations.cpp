#include "styles/annotations.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/text.h"

namespace vf {

namespace {

constexpr double kMm = 72.0 / 25.4;
constexpr double kInset = 4.0 * kMm;  // from the printable box's edges
const Colour kInk{0.1, 0.1, 0.1, 1.0};

// Layout estimates a text's width (DejaVu Sans averages about 0.56 em a
// character) rather than measuring it: the drawing stays free of fonts, and
// the estimate only sets gaps and corners.
double textWidth(const std::string& t, double size) {
  size_t chars = 0;
  for (unsigned char c : t) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
  return 0.56 * size * double(chars);
}

struct Box {
  double x0, y0, x1, y1;
};

// A w × h box in the printable box's named corner, kInset from its edges.
Box inCorner(const PageBox& pb, const std::string& position, double w, double h) {
  const bool right = position.find("right") != std::string::npos, top = position.rfind("top", 0) == 0;
  const double x0 = right ? pb.x + pb.width - kInset - w : pb.x + kInset;
  const double y0 = top ? pb.y + kInset : pb.y + pb.height - kInset - h;
  return {x0, y0, x0 + w, y0 + h};
}

// Where the swarms' marks lie on the page (the printable box when none).
Box marksBox(const Drawing& d) {
  Box b{1e30, 1e30, -1e30, -1e30};
  for (const Mark& m : d.marks.marks) {
    const float grow = m.kind == Mark::Kind::Dot ? m.size : 0.5f * m.size;
    for (uint32_t k = 0; k < m.count; ++k) {
      const PagePoint& p = d.marks.point(m, k);
      b = {std::min(b.x0, double(p[0] - grow)), std::min(b.y0, double(p[1] - grow)),
           std::max(b.x1, double(p[0] + grow)), std::max(b.y1, double(p[1] + grow))};
    }
  }
  if (b.x0 > b.x1) return {d.clip.x, d.clip.y, d.clip.x + d.clip.width, d.clip.y + d.clip.height};
  return b;
}

// What a swarm's legend swatch shows: its commonest colour, and a dot or a
// line as most of its marks are.
struct Swatch {
  Colour colour = kInk;
  bool dots = true;
  bool any = false;
};

std::vector<Swatch> swatches(const Drawing& d) {
  std::vector<Swatch> out(d.layers.size());
  std::vector<std::map<std::array<double, 4>, size_t>> colours(d.layers.size());
  std::vector<size_t> dots(d.layers.size(), 0), lines(d.layers.size(), 0);
  for (const Mark& m : d.marks.marks) {
    ++colours[m.layer][{m.colour.r, m.colour.g, m.colour.b, m.colour.a}];
    (m.kind == Mark::Kind::Dot ? dots : lines)[m.layer]++;
  }
  for (size_t k = 0; k < out.size(); ++k) {
    size_t best = 0;
    for (const auto& [c, n] : colours[k])
      if (n > best) {
        best = n;
        out[k].colour = Colour{c[0], c[1], c[2], c[3]};
      }
    out[k].dots = dots[k] >= lines[k];
    out[k].any = dots[k] + lines[k] > 0;
  }
  return out;
}

void scaleBar(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame) {
  // Page points per patient mm at the camera target's depth: exact for an
  // orthographic view, at the focus for a perspective one (the bar says so).
  const double perMm = view.camera.scale() / frame.windowLength();
  const double length = a.barLengthMm * perMm;
  const double room = d.clip.width - 2 * kInset;
  if (!(length <= room))
    badInput(a.barLocation + ": scale_bar: " + formatNumber(a.barLengthMm) + " mm is " +
             formatNumber(std::round(length / kMm * 10) / 10) + " mm on the page, more than the " +
             formatNumber(std::round(room / kMm * 10) / 10) + " mm there is: give a shorter length_mm");
  const std::string label =
      formatNumber(a.barLengthMm) + " mm" + (view.camera.perspective() ? " at the focus" : "");
  const double h = a.fontPt * 1.2 + 3.0;
  const double w = std::max(length, textWidth(label, a.fontPt));
  const Box b = inCorner(d.clip, a.barPosition, w, h);
  // Bar and label centred in the box, which is as wide as the wider of
  // them: a label longer than the bar ("10 mm at the focus") stays inside.
  const double x0 = 0.5 * (b.x0 + b.x1 - length), y = b.y1;
  AnnotationGroup g{"scale-bar", {}, {}};
  g.marks.stroke({PagePoint{float(x0), float(y)}, PagePoint{float(x0 + length), float(y)}}, 1.0f, kInk, 0.0f);
  g.texts.push_back({PagePoint{float(x0 + 0.5 * length), float(y - 3.0)}, float(a.fontPt), label,
                     TextMark::Anchor::Middle, kInk});
  d.annotations.push_back(std::move(g));
}

void legend(Drawing& d, const AnnotationSettings& a) {
  const std::vector<Swatch> sw = swatches(d);
  std::vector<size_t> rows;
  double textW = 0;
  for (size_t k = 0; k < d.layers.size(); ++k) {
    if (!sw[k].any) continue;
    rows.push_back(k);
    textW = std::max(textW, textWidth(d.layers[k].name, a.fontPt));
  }
  if (rows.empty()) return;
  const double rowH = 1.5 * a.fontPt, swatchW = 1.2 * a.fontPt, gap = 0.5 * a.fontPt;
  const Box b = inCorner(d.clip, a.legendPosition, swatchW + gap + textW, rowH * double(rows.size()));
  AnnotationGroup g{"legend", {}, {}};
  for (size_t r = 0; r < rows.size(); ++r) {
    const Swatch& s = sw[rows[r]];
    const float y = float(b.y0 + rowH * (double(r) + 0.5));
    if (s.dots) g.marks.dot(float(b.x0 + 0.5 * swatchW), y, float(0.25 * a.fontPt), s.colour, 0.0f);
    else g.marks.stroke({PagePoint{float(b.x0), y}, PagePoint{float(b.x0 + swatchW), y}}, 1.0f, s.colour, 0.0f);
    g.texts.push_back({PagePoint{float(b.x0 + swatchW + gap), float(y + 0.35 * a.fontPt)}, float(a.fontPt),
                       d.layers[rows[r]].name, TextMark::Anchor::Start, kInk});
  }
  d.annotations.push_back(std::move(g));
}

// Label layout (issue 33): the gap between the drawing and its columns,
// the spacing of a column's lines, a text's box about its baseline.
constexpr double kLabelGap = 3.0 * kMm;
double labelSpacing(const AnnotationSettings& a) { return 1.4 * a.fontPt; }
double ascent(double size) { return 0.75 * size; }
double descent(double size) { return 0.25 * size; }

bool segmentsCross(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy) {
  auto side = [](double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
  };
  const double d1 = side(cx, cy, dx, dy, ax, ay), d2 = side(cx, cy, dx, dy, bx, by);
  const double d3 = side(ax, ay, bx, by, cx, cy), d4 = side(ax, ay, bx, by, dx, dy);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// Positions `want` (sorted) moved as little as possible (least squares) so
// that neighbours are at least `sp` apart, in order, within [lo, hi].
std::vector<double> spread(const std::vector<double>& want, double sp, double lo, double hi) {
  struct Cluster {
    size_t first, n;
    double sum;  // Σ (want_j − (j − first)·sp)
    double start() const { return sum / double(n); }
  };
  std::vector<Cluster> cs;
  for (size_t i = 0; i < want.size(); ++i) {
    Cluster c{i, 1, want[i]};
    while (!cs.empty() && cs.back().start() + double(cs.back().n) * sp > c.start()) {
      const Cluster p = cs.back();
      cs.pop_back();
      c = {p.first, p.n + c.n, p.sum + c.sum - double(c.n) * double(p.n) * sp};
    }
    cs.push_back(c);
  }
  std::vector<double> y(want.size());
  for (const Cluster& c : cs)
    for (size_t k = 0; k < c.n; ++k) y[c.first + k] = c.start() + double(k) * sp;
  // Within the column's height: pushed down from the top, then up from the
  // bottom (a column too full for its height keeps the top free of overlap).
  for (size_t i = 0; i < y.size(); ++i) y[i] = std::max(y[i], i ? y[i - 1] + sp : lo);
  for (size_t i = y.size(); i-- > 0;) y[i] = std::min(y[i], i + 1 < y.size() ? y[i + 1] - sp : hi);
  for (size_t i = 0; i < y.size(); ++i) y[i] = std::max(y[i], i ? y[i - 1] + sp : lo);
  return y;
}

std::string mmText(const Vec3d& v) {
  return "[" + formatNumber(v.x()) + ", " + formatNumber(v.y()) + ", " + formatNumber(v.z()) + "]";
}

void labels(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame,
            const LabelAnchors& anchors) {
  const Box mb = marksBox(d);
  const double sp = labelSpacing(a);
  struct Placed {
    size_t index;
    double px = 0, py = 0;  // the anchor (or the projected `at`) on the page
    double y = 0;           // the text's middle line
    bool left = false, leader = false, byHand = false;
  };
  std::vector<Placed> placed;
  // Page point of a window point: the camera's page is the printable box's;
  // composition moved the marks by its corner, and the labels go with them.
  auto onPage = [&](const Vec3d& w, double& x, double& y) {
    const Camera::Projected pr = view.camera.project(w);
    x = pr.x + d.clip.x;
    y = pr.y + d.clip.y;
    return pr.inFront;
  };
  for (size_t i = 0; i < a.labels.size(); ++i) {
    const AnnotationSettings::Label& l = a.labels[i];
    bool known = l.on.empty();
    // The visible flies within snap_mm, nearest first; the first whose page
    // point is a label spacing from the anchors already placed, so two
    // labels of one place get two anchors a line apart, not one.
    std::vector<std::pair<double, Vec3d>> near;
    for (const LabelAnchors::Swarm& s : anchors.swarms) {
      if (!l.on.empty() && s.name != l.on) continue;
      known = true;
      for (const Vec3d& w : s.visible) {
        const double dist = (frame.windowToPatient(w) - l.at).length();
        if (dist <= l.snapMm) near.push_back({dist, w});
      }
    }
    if (!known) badInput(l.location + ": [[annotations.label]] \"" + l.text + "\": on = \"" + l.on + "\" names no swarm");
    std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    Placed p{i};
    bool found = false;
    for (int pass = 0; pass < 2 && !found; ++pass)
      for (const auto& [dist, w] : near) {
        double x, y;
        if (!onPage(w, x, y)) continue;
        bool apart = true;
        for (const Placed& q : placed)
          if (q.leader && std::hypot(q.px - x, q.py - y) < sp) apart = false;
        if (pass == 0 && !apart) continue;
        p.px = x;
        p.py = y;
        found = true;
        break;
      }
    if (!found) {
      const std::string of = l.on.empty() ? "of any swarm" : "of swarm \"" + l.on + "\"";
      if (anchors.warn)
        anchors.warn(l.location + ": [[annotations.label]] \"" + l.text + "\": nothing " + of + " is seen within " +
                     formatNumber(l.snapMm) + " mm of at = " + mmText(l.at) + ": " +
                     (l.leader ? "not drawn (give a larger snap_mm, or leader = false to draw it without a leader)"
                               : "drawn without a leader"));
      if (l.leader) continue;
      onPage(frame.patientToWindow(l.at), p.px, p.py);
    }
    p.leader = found && l.leader;
    p.byHand = l.hasPosition;
    p.left = p.px < 0.5 * (mb.x0 + mb.x1);
    p.y = p.py;
    placed.push_back(p);
  }
  // Columns beside the drawing's box, each label on its anchor's side; a
  // column with more labels than lines spills those nearest the middle.
  const double top = d.clip.y + kInset + ascent(a.fontPt), bottom = d.clip.y + d.clip.height - kInset - descent(a.fontPt);
  const size_t lines = size_t(std::max(0.0, std::floor((bottom - top) / sp))) + 1;
  for (int pass = 0; pass < 2; ++pass)
    for (bool left : {true, false}) {
      std::vector<Placed*> side;
      for (auto& p : placed)
        if (!p.byHand && p.left == left) side.push_back(&p);
      if (side.size() <= lines) continue;
      std::sort(side.begin(), side.end(), [&](const Placed* x, const Placed* y) { return left ? x->px > y->px : x->px < y->px; });
      for (size_t k = 0; k < side.size() - lines; ++k) side[k]->left = !left;
    }
  // A column keeps clear of the scale bar and the legend in its corners.
  std::array<double, 2> lo{top, top}, hi{bottom, bottom};
  for (const AnnotationGroup& g : d.annotations) {
    Box b{1e30, 1e30, -1e30, -1e30};
    auto grow = [&](double x0, double y0, double x1, double y1) {
      b = {std::min(b.x0, x0), std::min(b.y0, y0), std::max(b.x1, x1), std::max(b.y1, y1)};
    };
    for (const TextMark& t : g.texts) {
      const auto tb = annotationTextBox(t);
      grow(tb[0], tb[1], tb[2], tb[3]);
    }
    for (const Mark& m : g.marks.marks)
      for (uint32_t k = 0; k < m.count; ++k) {
        const PagePoint& q = g.marks.point(m, k);
        grow(q[0] - m.size, q[1] - m.size, q[0] + m.size, q[1] + m.size);
      }
    if (b.x0 > b.x1) continue;
    const int s = 0.5 * (b.x0 + b.x1) < d.clip.x + 0.5 * d.clip.width ? 0 : 1;
    if (0.5 * (b.y0 + b.y1) < d.clip.y + 0.5 * d.clip.height) lo[s] = std::max(lo[s], b.y1 + 0.5 * sp + ascent(a.fontPt));
    else hi[s] = std::min(hi[s], b.y0 - 0.5 * sp - descent(a.fontPt));
  }
  for (bool left : {true, false}) {
    std::vector<Placed*> side;
    for (auto& p : placed)
      if (!p.byHand && p.left == left) side.push_back(&p);
    std::stable_sort(side.begin(), side.end(), [](const Placed* x, const Placed* y) { return x->py < y->py; });
    std::vector<double> want;
    for (const Placed* p : side) want.push_back(p->py);
    const int s = left ? 0 : 1;
    const std::vector<double> y = spread(want, sp, lo[s], std::max(lo[s], hi[s]));
    for (size_t k = 0; k < side.size(); ++k) side[k]->y = y[k];
  }
  // The text's near end (where its leader starts) and its baseline start.
  auto textX = [&](const Placed& p, double tw) {
    const double x = p.left ? mb.x0 - kLabelGap : mb.x1 + kLabelGap;
    return p.left ? std::max(x, d.clip.x + kInset + tw) : std::min(x, d.clip.x + d.clip.width - kInset - tw);
  };
  auto leaderFrom = [&](const Placed& p) {
    const double tw = textWidth(a.labels[p.index].text, a.fontPt), x = textX(p, tw);
    return p.left ? x + 0.3 * a.fontPt : x - 0.3 * a.fontPt;
  };
  // Leaders of one column that cross swap their lines: each swap shortens
  // the leaders in all, so it ends; labels in anchor order mostly need none.
  for (bool left : {true, false}) {
    std::vector<Placed*> side;
    for (auto& p : placed)
      if (!p.byHand && p.leader && p.left == left) side.push_back(&p);
    for (size_t round = 0, swapped = 1; swapped && round < 4 * side.size() * side.size() + 4; ++round) {
      swapped = 0;
      for (size_t i = 0; i < side.size(); ++i)
        for (size_t j = i + 1; j < side.size(); ++j) {
          Placed &p = *side[i], &q = *side[j];
          if (segmentsCross(leaderFrom(p), p.y, p.px, p.py, leaderFrom(q), q.y, q.px, q.py)) {
            std::swap(p.y, q.y);
            ++swapped;
          }
        }
    }
  }
  for (const Placed& p : placed) {
    const AnnotationSettings::Label& l = a.labels[p.index];
    const double tw = textWidth(l.text, a.fontPt);
    AnnotationGroup g{"label-" + std::to_string(p.index + 1), {}, {}};
    double fromX, fromY;
    if (p.byHand) {
      const double x = l.position[0] * kMm, base = l.position[1] * kMm;
      g.texts.push_back({PagePoint{float(x), float(base)}, float(a.fontPt), l.text, TextMark::Anchor::Start, kInk});
      // From the text's end nearer the anchor, at its middle line.
      const double mid = base - 0.35 * a.fontPt;
      fromX = p.px < x ? x - 0.3 * a.fontPt : p.px > x + tw ? x + tw + 0.3 * a.fontPt : x + 0.5 * tw;
      fromY = p.px >= x && p.px <= x + tw ? (p.py < mid ? base - ascent(a.fontPt) - 1.0 : base + descent(a.fontPt) + 1.0)
                                          : mid;
    } else {
      const double x = textX(p, tw);
      g.texts.push_back({PagePoint{float(x), float(p.y + 0.35 * a.fontPt)}, float(a.fontPt), l.text,
                         p.left ? TextMark::Anchor::End : TextMark::Anchor::Start, kInk});
      fromX = leaderFrom(p);
      fromY = p.y;
    }
    if (p.leader) {
      g.marks.stroke({PagePoint{float(fromX), float(fromY)}, PagePoint{float(p.px), float(p.py)}}, 0.4f, kInk, 0.0f);
      g.marks.dot(float(p.px), float(p.py), 0.8f, kInk, 0.0f);
    }
    d.annotations.push_back(std::move(g));
  }
}

}  // namespace

const char* annotationPositions() { return "bottom-left, bottom-right, top-left, top-right"; }

bool isAnnotationPosition(const std::string& p) {
  return p == "bottom-left" || p == "bottom-right" || p == "top-left" || p == "top-right";
}

void annotate(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame,
              const LabelAnchors& anchors) {
  if (a.scaleBar) scaleBar(d, a, view, frame);
  if (a.legend) legend(d, a);
  if (!a.labels.empty()) labels(d, a, view, frame, anchors);
}

std::array<double, 4> annotationTextBox(const TextMark& t) {
  const double w = textWidth(t.text, t.size);
  const double x0 = t.anchor == TextMark::Anchor::Start ? t.at[0] : t.anchor == TextMark::Anchor::End ? t.at[0] - w
                                                                                                       : t.at[0] - 0.5 * w;
  return {x0, t.at[1] - ascent(t.size), x0 + w, t.at[1] + descent(t.size)};
}

void reserveLabelRoom(View& view, const AnnotationSettings& a, const Volume& frame,
                      const std::vector<const Swarm*>& swarms) {
  const double w = view.camera.pageWidth(), h = view.camera.pageHeight();
  const FlyBox box = projectedFlyBox(view.camera, swarms);
  const double x0 = box.x0, x1 = box.x1;
  if (!(x1 > x0)) return;
  const double m = 0.5 * (x0 + x1);
  double leftW = 0, rightW = 0;
  for (const AnnotationSettings::Label& l : a.labels) {
    if (l.hasPosition) continue;
    const Camera::Projected pr = view.camera.project(frame.patientToWindow(l.at));
    double& side = pr.x < m ? leftW : rightW;
    side = std::max(side, textWidth(l.text, a.fontPt));
  }
  // Each side with labels needs its widest text, the gap and the inset
  // (and a little for the marks' own size) beside the drawing.
  const double roomL = leftW > 0 ? leftW + kLabelGap + kInset + 2.0 : 0.0;
  const double roomR = rightW > 0 ? rightW + kLabelGap + kInset + 2.0 : 0.0;
  if (roomL + roomR <= 0) return;
  const double f = std::clamp((w - roomL - roomR) / (x1 - x0), 0.1, 1.0);
  const double centre = 0.5 * (roomL + w - roomR);
  view.camera.reframe(m - (centre - 0.5 * w) / f, 0.5 * h, f);
}

}  // namespace vf
