// The plotter SVG. What differs from the picture SVG (svg_writer.cpp), and
// why: a plotter draws strokes with one pen per layer, so fills are left
// out, and it would draw what a clip path hides, so strokes are cut at the
// printable box instead; the page is in millimetres because the plotting
// software takes the document size as the plot size; and the paths are
// written in the order they should be drawn, since the AxiDraw software
// plots in document order unless told to reorder.
#include "output/plot_writer.h"

#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/tally.h"
#include "output/dot_batches.h"
#include "output/output_file.h"
#include "output/svg_text.h"
#include "output/plot_order.h"

namespace vf {

namespace {

constexpr double kMmPerPt = 25.4 / 72.0;


bool finite(const PagePoint& p) { return std::isfinite(p[0]) && std::isfinite(p[1]); }

bool inside(const PagePoint& p, const PageBox& b) {
  return p[0] >= b.x && p[0] <= b.x + b.width && p[1] >= b.y && p[1] <= b.y + b.height;
}

PagePoint toMm(const PagePoint& p) { return {float(p[0] * kMmPerPt), float(p[1] * kMmPerPt)}; }

// Liang–Barsky: the part [t0, t1] of a→b inside the box; false when none
// (touching a corner is none, unless the segment is a point inside).
bool clipSegment(const PagePoint& a, const PagePoint& b, const PageBox& box, double& t0, double& t1) {
  const double dx = double(b[0]) - a[0], dy = double(b[1]) - a[1];
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a[0] - box.x, box.x + box.width - a[0], a[1] - box.y, box.y + box.height - a[1]};
  t0 = 0;
  t1 = 1;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, r);
    else t1 = std::min(t1, r);
    if (t0 > t1) return false;
  }
  return t1 > t0 || (dx == 0 && dy == 0);
}

// A stroke's pieces inside the box, in millimetres: a new piece wherever it
// comes back in.
void addClippedStroke(const MarkList& ml, const Mark& m, const PageBox& box, float width, PenPaths& out) {
  std::vector<PagePoint> piece;
  auto flush = [&] {
    if (piece.size() >= 2) out.add(piece.data(), piece.size(), width);
    piece.clear();
  };
  for (uint32_t k = 1; k < m.count; ++k) {
    const PagePoint &a = ml.point(m, k - 1), &b = ml.point(m, k);
    double t0, t1;
    if (!finite(a) || !finite(b) || !clipSegment(a, b, box, t0, t1)) {
      flush();
      continue;
    }
    auto at = [&](double t) {
      return toMm({float(a[0] + (double(b[0]) - a[0]) * t), float(a[1] + (double(b[1]) - a[1]) * t)});
    };
    if (piece.empty() || t0 > 0) {
      flush();
      piece.push_back(at(t0));
    }
    piece.push_back(t1 < 1 ? at(t1) : toMm(b));
    if (t1 < 1) flush();
  }
  flush();
}

// One pen: a swarm layer's taps and strokes (or the annotations'), clipped,
// in paint order.
struct Pen {
  size_t number = 0;  // its layer's label starts with it
  std::string name;
  Colour colour;
  PenPaths paths;
  std::vector<PenVisit> order;  // of `paths` once merged and ordered
  Tally<std::array<double, 4>> colours;  // of its marks

  void add(const MarkList& ml, const Mark& m, const PageBox& clip, PlotStats& st) {
    if (m.kind == Mark::Kind::Fill) {
      ++st.fillsDropped;
      return;
    }
    colours.add({m.colour.r, m.colour.g, m.colour.b, m.colour.a});
    if (m.kind == Mark::Kind::Stroke) {
      addClippedStroke(ml, m, clip, float(m.size * kMmPerPt), paths);
      return;
    }
    // The other writers' size classes, so taps of one size share a path.
    const float dia = float(dotDiameter(m.size) * kMmPerPt);
    if (dia > 0 && m.count > 0 && finite(ml.point(m)) && inside(ml.point(m), clip)) {
      const PagePoint mm = toMm(ml.point(m));
      paths.add(&mm, 1, dia);
    }
  }

  // The colour most of its marks have, first seen on a tie.
  void chooseColour() {
    if (colours.empty()) return;
    const auto& c = colours.commonest();
    colour = Colour{c[0], c[1], c[2], 1.0};
  }
};

// The text's strokes are as wide as DejaVu Sans's stems (the SVG's font:
// 'l' is 0.091 em, 'I' 0.099 em), so the preview has the SVG's weight; the
// plotter draws them with the annotations' pen whatever the width.
constexpr float kTextStrokeEm = 0.09f;

// A pen per swarm layer, then one for the annotations' marks (the scale bar,
// leaders, legend swatches) and their text in Hershey strokes when there are
// any: the strokes are marks of that pen like the others, clipped, merged and
// ordered with them. Without the font the text is left out (counted).
std::vector<Pen> collectPens(const Drawing& d, const PlotOptions& o, PlotStats& st) {
  std::vector<Pen> pens(d.layers.size());
  for (size_t k = 0; k < pens.size(); ++k) pens[k].name = d.layers[k].name;
  for (const Mark& m : d.marks.marks) {
    if (m.layer >= pens.size())
      internalError("plotter SVG: a mark of layer " + std::to_string(m.layer) + " of " + std::to_string(pens.size()));
    pens[m.layer].add(d.marks, m, d.clip, st);
  }
  if (!d.annotations.empty()) {
    Pen& notes = pens.emplace_back();
    notes.name = "annotations";
    bool anyText = false;
    for (const AnnotationGroup& a : d.annotations) anyText = anyText || !a.texts.empty();
    const StrokeFont font(anyText ? o.hersheyDir : std::string());
    for (const AnnotationGroup& a : d.annotations) {
      for (const Mark& m : a.marks.marks) notes.add(a.marks, m, d.clip, st);
      if (!font.available()) {
        st.textsDropped += a.texts.size();
        continue;
      }
      for (const TextMark& t : a.texts) {
        MarkList glyphs;
        for (const auto& line : font.strokes(t, &st.charsReplaced))
          glyphs.stroke(line, kTextStrokeEm * t.size, t.colour, 0);
        for (const Mark& m : glyphs.marks) notes.add(glyphs, m, d.clip, st);
        ++st.textsPlotted;
      }
    }
  }
  for (size_t k = 0; k < pens.size(); ++k) {
    pens[k].number = k + 1;
    pens[k].chooseColour();
  }
  return pens;
}

// The width most of the pen's paths have (first in drawing order on a tie):
// set once on its layer.
float commonWidth(const Pen& pen) {
  std::map<float, std::pair<size_t, size_t>> counts;
  for (size_t k = 0; k < pen.order.size(); ++k)
    ++counts.try_emplace(pen.paths.paths[pen.order[k].path].width, 0, k).first->second.first;
  auto best = counts.begin();
  for (auto it = counts.begin(); it != counts.end(); ++it)
    if (it->second.first > best->second.first ||
        (it->second.first == best->second.first && it->second.second < best->second.second))
      best = it;
  return best->first;
}

// The pen's paths in plotting order, consecutive ones of one width as the
// subpaths of one <path>: the plotter lifts the pen between subpaths, and
// far fewer elements keep the file small and Inkscape responsive.
void writePen(pugi::xml_node svg, const Pen& pen) {
  const std::string number = std::to_string(pen.number);
  pugi::xml_node g = svg.append_child("g");
  g.append_attribute("id") = ("pen-" + number).c_str();
  g.append_attribute("inkscape:groupmode") = "layer";
  g.append_attribute("inkscape:label") = (number + " " + pen.name).c_str();
  g.append_attribute("fill") = "none";
  g.append_attribute("stroke") = svgColour(pen.colour).c_str();
  const float width = commonWidth(pen);
  g.append_attribute("stroke-width") = svgNumber(width, 4).c_str();
  g.append_attribute("stroke-linecap") = "round";
  g.append_attribute("stroke-linejoin") = "round";
  std::vector<PagePoint> pts;
  for (size_t k = 0; k < pen.order.size();) {
    const float w = pen.paths.paths[pen.order[k].path].width;
    std::string d;
    for (; k < pen.order.size() && pen.paths.paths[pen.order[k].path].width == w; ++k) {
      visitPoints(pen.paths, pen.order[k], pts);
      for (size_t j = 0; j < pts.size(); ++j) {
        d += j == 0 ? "M" : j == 1 ? "L" : " ";
        d += svgNumber(pts[j][0]);
        d += ' ';
        d += svgNumber(pts[j][1]);
      }
      if (pts.size() == 1) d += "h0";  // a pen tap
    }
    pugi::xml_node path = g.append_child("path");
    path.append_attribute("d") = d.c_str();
    if (w != width) path.append_attribute("stroke-width") = svgNumber(w, 4).c_str();
  }
}

// "12,345"
std::string grouped(size_t n) {
  std::string s = std::to_string(n);
  for (int at = int(s.size()) - 3; at > 0; at -= 3) s.insert(size_t(at), ",");
  return s;
}

std::string length(double mm) {
  char buf[32];
  if (mm < 1000) std::snprintf(buf, sizeof buf, "%.0f mm", mm);
  else std::snprintf(buf, sizeof buf, mm < 100000 ? "%.1f m" : "%.0f m", mm / 1000);
  return buf;
}

std::string duration(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.0f h %.0f min", std::floor(s / 3600), std::floor(std::fmod(s, 3600) / 60));
  return buf;
}

void checkOptions(const std::string& path, const PlotOptions& o) {
  if (!(o.mergeMm >= 0) || !std::isfinite(o.mergeMm))
    badInput(path, "the plotter merge tolerance must be 0 mm or more");
  if (!(o.speedMmS > 0) || !std::isfinite(o.speedMmS)) badInput(path, "the plotter speed must be a positive mm/s");
  if (!(o.penUpSpeedMmS >= 0) || !std::isfinite(o.penUpSpeedMmS))
    badInput(path, "the plotter pen-up speed must be a positive mm/s (0 = the pen-down speed)");
  if (!(o.liftSeconds >= 0) || !std::isfinite(o.liftSeconds))
    badInput(path, "the plotter lift time must be 0 s or more");
}

}  // namespace

double plotSeconds(double penDownMm, double penUpMm, size_t lifts, const PlotOptions& o) {
  const double up = o.penUpSpeedMmS > 0 ? o.penUpSpeedMmS : o.speedMmS;
  return penDownMm / o.speedMmS + penUpMm / up + double(lifts) * o.liftSeconds;
}

void writePlotterSvg(const Drawing& d, const std::string& path, const PlotOptions& o, PlotStats* stats) {
  checkOptions(path, o);
  PlotStats st;
  std::vector<Pen> pens = collectPens(d, o, st);
  const PagePoint home{0, 0};  // the plotter parks at the page's top left
  const auto t0 = std::chrono::steady_clock::now();
  for (Pen& pen : pens) {
    if (pen.paths.paths.empty()) continue;
    st.penUpNaiveMm += penUpLength(pen.paths, paintOrder(pen.paths), home);
    pen.paths = mergePaths(pen.paths, o.mergeMm);
    pen.order = orderPaths(pen.paths, home, o.improveWork);
    st.penUpMm += penUpLength(pen.paths, pen.order, home);
    st.penDownMm += penDownLength(pen.paths);
    st.paths += pen.paths.paths.size();
    for (const auto& q : pen.paths.paths) st.dots += q.tap();
    ++st.pens;
  }
  st.orderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  st.lifts = st.paths;
  st.seconds = plotSeconds(st.penDownMm, st.penUpMm, st.lifts, o);

  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node svg = doc.append_child("svg");
  svg.append_attribute("xmlns") = "http://www.w3.org/2000/svg";
  svg.append_attribute("xmlns:inkscape") = "http://www.inkscape.org/namespaces/inkscape";
  svg.append_attribute("version") = "1.1";
  const std::string w = svgNumber(d.width * kMmPerPt), h = svgNumber(d.height * kMmPerPt);
  svg.append_attribute("width") = (w + "mm").c_str();
  svg.append_attribute("height") = (h + "mm").c_str();
  svg.append_attribute("viewBox") = ("0 0 " + w + " " + h).c_str();
  for (const Pen& pen : pens)
    if (!pen.order.empty()) writePen(svg, pen);
  std::ostringstream text;
  doc.save(text, "", pugi::format_indent | pugi::format_no_declaration, pugi::encoding_utf8);
  writeOutputBytes(path, text.str());
  if (stats) *stats = st;
}

std::string plotSummary(const PlotStats& s, const PlotOptions& o) {
  std::string out = "plot: " + grouped(s.pens) + (s.pens == 1 ? " pen, " : " pens, ") + grouped(s.paths) +
                    (s.paths == 1 ? " path" : " paths");
  if (s.dots) out += " (" + grouped(s.dots) + (s.dots == 1 ? " pen tap)" : " pen taps)");
  out += ", pen down " + length(s.penDownMm) + ", pen up " + length(s.penUpMm) + " (drawing order: " +
         length(s.penUpNaiveMm) + "), " + grouped(s.lifts) + (s.lifts == 1 ? " lift" : " lifts") + ", about " +
         duration(s.seconds) + " at " + svgNumber(o.speedMmS) + " mm/s";
  if (o.penUpSpeedMmS > 0 && o.penUpSpeedMmS != o.speedMmS) out += " (pen up " + svgNumber(o.penUpSpeedMmS) + " mm/s)";
  if (s.charsReplaced)
    out += "; " + grouped(s.charsReplaced) + (s.charsReplaced == 1 ? " character" : " characters") +
           " the plotter font lacks drawn as '?'";
  if (s.fillsDropped || s.textsDropped) {
    out += "; left out (strokes only): ";
    if (s.fillsDropped) out += grouped(s.fillsDropped) + (s.fillsDropped == 1 ? " fill" : " fills");
    if (s.fillsDropped && s.textsDropped) out += ", ";
    if (s.textsDropped)
      out += grouped(s.textsDropped) + (s.textsDropped == 1 ? " text" : " texts") + " (no Hershey font)";
  }
  return out;
}

}  // namespace vf
