// SVG written with pugixml rather than Cairo's SVG surface, for two reasons
// measured on the demo head (19,332 dots): Cairo writes every dot as a
// four-Bezier path with a full style string (262 bytes a dot, 26 MB per
// 100k) and it cannot name groups, so its swarms could not become Inkscape
// layers. Here every run of one swarm's marks (one per swarm unless the
// scene interleaves) is a group Inkscape shows as a layer named after the
// swarm, with the swarm's colour and line width set once on it; a dot is a
// zero-length round-capped subpath, the dots of one size in one <path>.
// Geometry and paint order are exactly those Cairo paints into the PDF and
// PNG.
#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/tally.h"
#include "output/dot_batches.h"
#include "output/output_file.h"
#include "output/svg_text.h"
#include "output/writer.h"

namespace vf {

namespace {


bool sameColour(const Colour& a, const Colour& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a;
}

void setPaint(pugi::xml_node n, const char* what, const Colour& c) {
  n.append_attribute(what) = svgColour(c).c_str();
  if (c.a < 1.0) n.append_attribute((std::string(what) + "-opacity").c_str()) = svgNumber(c.a).c_str();
}

std::string pointsText(const MarkList& ml, const Mark& m, bool path) {
  std::string s;
  s.reserve(m.count * 16);
  for (size_t k = 0; k < m.count; ++k) {
    const auto& p = ml.point(m, k);
    // A path's lineto is implicit after its first coordinate pair.
    if (path) s += k == 0 ? "M" : k == 1 ? "L" : " ";
    else if (k) s += ' ';
    s += svgNumber(p[0]);
    s += path ? " " : ",";
    s += svgNumber(p[1]);
  }
  return s;
}

// What a layer sets once: the colour most of its marks have (first seen on
// a tie) and the width most of its strokes have.
struct LayerStyle {
  Colour colour;
  float width = 0;
  bool hasWidth = false;
};

LayerStyle layerStyle(const MarkList& ml, size_t begin, size_t end) {
  Tally<std::array<double, 4>> colours;
  Tally<float> widths;
  for (size_t i = begin; i < end; ++i) {
    const Mark& m = ml.marks[i];
    colours.add({m.colour.r, m.colour.g, m.colour.b, m.colour.a});
    if (m.kind == Mark::Kind::Stroke) widths.add(m.size);
  }
  LayerStyle st;
  if (!colours.empty()) {
    const auto& c = colours.commonest();
    st.colour = Colour{c[0], c[1], c[2], c[3]};
  }
  if (!widths.empty()) {
    st.width = widths.commonest();
    st.hasWidth = true;
  }
  return st;
}

// Dots are zero-length round-capped subpaths, one <path> per batch
// (output/dot_batches.h): "M x y h0" is about 17 bytes a dot. Strokes and
// dots take the layer's stroke colour and width unless theirs differ.
void writeMarks(pugi::xml_node layer, const Drawing& d, size_t begin, size_t end, const LayerStyle& st) {
  const MarkList& ml = d.marks;
  auto strokePaint = [&](pugi::xml_node n, const Colour& c) {
    if (!sameColour(c, st.colour)) setPaint(n, "stroke", c);
  };
  for (size_t i = begin; i < end;) {
    const Mark& m = ml.marks[i];
    if (m.kind == Mark::Kind::Dot) {
      i = forEachDotBatch(ml, i, end, [&](const DotBatch& b) {
        if (!(b.diameter > 0)) return;
        std::string path;
        path.reserve(b.dots.size() * 18);
        for (uint32_t k : b.dots) {
          const auto& p = ml.point(ml.marks[k]);
          path += "M";
          path += svgNumber(p[0]);
          path += " ";
          path += svgNumber(p[1]);
          path += "h0";
        }
        pugi::xml_node n = layer.append_child("path");
        n.append_attribute("d") = path.c_str();
        strokePaint(n, b.colour);
        n.append_attribute("stroke-width") = svgNumber(b.diameter).c_str();
      });
      continue;
    }
    if (m.kind == Mark::Kind::Fill) {
      pugi::xml_node n = layer.append_child("polygon");
      n.append_attribute("points") = pointsText(ml, m, false).c_str();
      setPaint(n, "fill", m.colour);
      n.append_attribute("stroke") = "none";
    } else {
      pugi::xml_node n = layer.append_child("path");
      n.append_attribute("d") = pointsText(ml, m, true).c_str();
      strokePaint(n, m.colour);
      if (!st.hasWidth || m.size != st.width) n.append_attribute("stroke-width") = svgNumber(m.size).c_str();
    }
    ++i;
  }
}

// Layer ids must be XML names and unique: the swarm's name reduced to
// letters, digits and '-', with the run number when a swarm has several, and
// a further number when two names reduce to the same id ("a b", "a-b").
std::string layerId(const std::string& name, int run, std::set<std::string>& used) {
  std::string id = "layer-";
  for (char ch : name) id += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '-';
  if (run > 1) id += "-" + std::to_string(run);
  std::string unique = id;
  for (int k = 2; !used.insert(unique).second; ++k) unique = id + "_" + std::to_string(k);
  return unique;
}

// The annotations' layer: each annotation a group with its id (the scale
// bar's "scale-bar" holds the bar as its one path), text kept as <text>.
void writeAnnotations(pugi::xml_node svg, const Drawing& d, std::set<std::string>& ids) {
  pugi::xml_node layer = svg.append_child("g");
  std::string id = "annotations";
  for (int k = 2; !ids.insert(id).second; ++k) id = "annotations_" + std::to_string(k);
  layer.append_attribute("id") = id.c_str();
  layer.append_attribute("inkscape:groupmode") = "layer";
  layer.append_attribute("inkscape:label") = "annotations";
  for (const AnnotationGroup& a : d.annotations) {
    pugi::xml_node g = layer.append_child("g");
    std::string gid = a.id;
    for (int k = 2; !ids.insert(gid).second; ++k) gid = a.id + "_" + std::to_string(k);
    g.append_attribute("id") = gid.c_str();
    for (const Mark& m : a.marks.marks) {
      pugi::xml_node n = g.append_child(m.kind == Mark::Kind::Fill ? "polygon" : "path");
      if (m.kind == Mark::Kind::Fill) {
        n.append_attribute("points") = pointsText(a.marks, m, false).c_str();
        setPaint(n, "fill", m.colour);
        continue;
      }
      const auto& p = a.marks.point(m);
      n.append_attribute("d") = (m.kind == Mark::Kind::Dot ? "M" + svgNumber(p[0]) + " " + svgNumber(p[1]) + "h0"
                                                          : pointsText(a.marks, m, true)).c_str();
      n.append_attribute("fill") = "none";
      setPaint(n, "stroke", m.colour);
      n.append_attribute("stroke-width") = svgNumber(m.kind == Mark::Kind::Dot ? dotDiameter(m.size) : m.size).c_str();
      n.append_attribute("stroke-linecap") = "round";
    }
    for (const TextMark& t : a.texts) {
      pugi::xml_node n = g.append_child("text");
      n.append_attribute("x") = svgNumber(t.at[0]).c_str();
      n.append_attribute("y") = svgNumber(t.at[1]).c_str();
      n.append_attribute("font-family") = kAnnotationFont;
      n.append_attribute("font-size") = svgNumber(t.size).c_str();
      if (t.anchor != TextMark::Anchor::Start)
        n.append_attribute("text-anchor") = t.anchor == TextMark::Anchor::Middle ? "middle" : "end";
      setPaint(n, "fill", t.colour);
      n.text().set(t.text.c_str());
    }
  }
}

}  // namespace

std::string svgText(const Drawing& d) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node svg = doc.append_child("svg");
  svg.append_attribute("xmlns") = "http://www.w3.org/2000/svg";
  svg.append_attribute("xmlns:inkscape") = "http://www.inkscape.org/namespaces/inkscape";
  svg.append_attribute("version") = "1.1";
  svg.append_attribute("width") = (svgNumber(d.width) + "pt").c_str();
  svg.append_attribute("height") = (svgNumber(d.height) + "pt").c_str();
  svg.append_attribute("viewBox") = ("0 0 " + svgNumber(d.width) + " " + svgNumber(d.height)).c_str();
  pugi::xml_node clip = svg.append_child("defs").append_child("clipPath");
  clip.append_attribute("id") = "printable";
  pugi::xml_node box = clip.append_child("rect");
  box.append_attribute("x") = svgNumber(d.clip.x).c_str();
  box.append_attribute("y") = svgNumber(d.clip.y).c_str();
  box.append_attribute("width") = svgNumber(d.clip.width).c_str();
  box.append_attribute("height") = svgNumber(d.clip.height).c_str();
  if (d.background.a > 0) {
    pugi::xml_node bg = svg.append_child("rect");
    bg.append_attribute("width") = "100%";
    bg.append_attribute("height") = "100%";
    setPaint(bg, "fill", d.background);
  }
  std::map<uint16_t, int> runsOf;
  std::set<std::string> ids{"printable"};
  for (const auto& run : d.runs()) {
    const int n = ++runsOf[run.layer];
    const std::string& name = d.layers.at(run.layer).name;
    pugi::xml_node g = svg.append_child("g");
    g.append_attribute("id") = layerId(name, n, ids).c_str();
    g.append_attribute("inkscape:groupmode") = "layer";
    g.append_attribute("inkscape:label") = (n > 1 ? name + " " + std::to_string(n) : name).c_str();
    g.append_attribute("clip-path") = "url(#printable)";
    const LayerStyle st = layerStyle(d.marks, run.begin, run.end);
    g.append_attribute("fill") = "none";
    setPaint(g, "stroke", st.colour);
    if (st.hasWidth) g.append_attribute("stroke-width") = svgNumber(st.width).c_str();
    g.append_attribute("stroke-linecap") = "round";
    g.append_attribute("stroke-linejoin") = "round";
    writeMarks(g, d, run.begin, run.end, st);
  }
  if (!d.annotations.empty()) writeAnnotations(svg, d, ids);
  std::ostringstream out;
  doc.save(out, "", pugi::format_indent | pugi::format_no_declaration, pugi::encoding_utf8);
  return out.str();
}

void writeSvg(const Drawing& d, const std::string& path) {
  writeOutputBytes(path, svgText(d));
}

}  // namespace vf
