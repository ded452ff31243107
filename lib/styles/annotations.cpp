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

void labels(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame,
            const std::function<bool(const Vec3d&)>& hidden) {
  const Box mb = marksBox(d);
  const double gap = 3.0 * kMm, lineH = 1.3 * a.fontPt;
  struct Placed {
    size_t index;
    double px, py, y;
    bool left, leader;
  };
  std::vector<Placed> placed;
  for (size_t i = 0; i < a.labels.size(); ++i) {
    const Vec3d w = frame.patientToWindow(a.labels[i].at);
    const Camera::Projected pr = view.camera.project(w);
    // The camera's page is the printable box's; composition moved the marks
    // by its corner, and the labels go with them.
    const double px = pr.x + d.clip.x, py = pr.y + d.clip.y;
    placed.push_back({i, px, py, py, px < 0.5 * (mb.x0 + mb.x1), pr.inFront && !hidden(w)});
  }
  // Outside the drawing's box, left or right as the point lies; on each
  // side in the points' order from the top, a line apart, within the page.
  for (bool left : {true, false}) {
    std::vector<Placed*> side;
    for (auto& p : placed)
      if (p.left == left) side.push_back(&p);
    std::stable_sort(side.begin(), side.end(), [](const Placed* x, const Placed* y) { return x->py < y->py; });
    double next = d.clip.y + kInset + a.fontPt;
    for (Placed* p : side) {
      p->y = std::max(p->y, next);
      next = p->y + lineH;
    }
    double limit = d.clip.y + d.clip.height - kInset;
    for (auto it = side.rbegin(); it != side.rend(); ++it) {
      (*it)->y = std::min((*it)->y, limit);
      limit = (*it)->y - lineH;
    }
  }
  for (const Placed& p : placed) {
    const std::string& text = a.labels[p.index].text;
    const double tw = textWidth(text, a.fontPt);
    double x = p.left ? mb.x0 - gap : mb.x1 + gap;
    x = p.left ? std::max(x, d.clip.x + kInset + tw) : std::min(x, d.clip.x + d.clip.width - kInset - tw);
    AnnotationGroup g{"label-" + std::to_string(p.index + 1), {}, {}};
    g.texts.push_back({PagePoint{float(x), float(p.y + 0.35 * a.fontPt)}, float(a.fontPt), text,
                       p.left ? TextMark::Anchor::End : TextMark::Anchor::Start, kInk});
    if (p.leader) {
      const double from = p.left ? x + 0.3 * a.fontPt : x - 0.3 * a.fontPt;
      g.marks.stroke({PagePoint{float(from), float(p.y)}, PagePoint{float(p.px), float(p.py)}}, 0.4f, kInk, 0.0f);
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
              const std::function<bool(const Vec3d&)>& hidden) {
  if (a.scaleBar) scaleBar(d, a, view, frame);
  if (a.legend) legend(d, a);
  if (!a.labels.empty()) labels(d, a, view, frame, hidden);
}

}  // namespace vf
