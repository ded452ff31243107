#include "writers/cairo_writer.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>

#include "core/error.h"
#include "core/file_io.h"

namespace vf {

namespace {

std::string extensionOf(const std::string& path) {
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

void paint(cairo_t* cr, const Drawing& d) {
  cairo_set_source_rgba(cr, d.background.r, d.background.g, d.background.b, d.background.a);
  cairo_paint(cr);
  for (const auto& layer : d.layers) {
    for (const auto& f : layer.fills) {
      if (f.points.size() < 3) continue;
      cairo_set_source_rgba(cr, f.colour.r, f.colour.g, f.colour.b, f.colour.a);
      cairo_new_path(cr);
      cairo_move_to(cr, f.points[0][0], f.points[0][1]);
      for (size_t i = 1; i < f.points.size(); ++i) cairo_line_to(cr, f.points[i][0], f.points[i][1]);
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    for (const auto& dot : layer.dots) {
      cairo_set_source_rgba(cr, dot.colour.r, dot.colour.g, dot.colour.b, dot.colour.a);
      cairo_new_path(cr);
      cairo_arc(cr, dot.x, dot.y, dot.radius, 0.0, 2.0 * M_PI);
      cairo_fill(cr);
    }
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (const auto& s : layer.strokes) {
      if (s.points.size() < 2) continue;
      cairo_set_source_rgba(cr, s.colour.r, s.colour.g, s.colour.b, s.colour.a);
      cairo_set_line_width(cr, s.width);
      cairo_new_path(cr);
      cairo_move_to(cr, s.points[0][0], s.points[0][1]);
      for (size_t i = 1; i < s.points.size(); ++i) cairo_line_to(cr, s.points[i][0], s.points[i][1]);
      cairo_stroke(cr);
    }
  }
}

// Cairo numbers SVG surfaces from a process-wide counter, so the second
// drawing a process writes would say id="surface13" where the first said
// "surface7". Renumbering by first appearance makes the bytes depend on the
// drawing alone, as they must for reproducible turntables and tests.
std::string renumberSvgSurfaces(const std::string& svg) {
  static const std::string key = "surface";
  std::map<std::string, int> number;
  std::string out;
  out.reserve(svg.size());
  size_t last = 0;
  for (size_t at = svg.find(key); at != std::string::npos; at = svg.find(key, last)) {
    size_t digits = at + key.size(), end = digits;
    while (end < svg.size() && std::isdigit(static_cast<unsigned char>(svg[end]))) ++end;
    out.append(svg, last, digits - last);
    if (end > digits) {
      auto [pos, added] = number.emplace(svg.substr(digits, end - digits), int(number.size()) + 1);
      out += std::to_string(pos->second);
    }
    last = end;
  }
  out.append(svg, last, std::string::npos);
  return out;
}

void check(cairo_status_t st, const std::string& path) {
  if (st != CAIRO_STATUS_SUCCESS)
    badInput(path, std::string("cannot write output: ") + cairo_status_to_string(st));
}

}  // namespace

bool isDrawingFormat(const std::string& path) {
  const std::string e = extensionOf(path);
  return e == "svg" || e == "pdf" || e == "png";
}

void writeDrawing(const Drawing& d, const std::string& path, const WriteOptions& opt) {
  const std::string ext = extensionOf(path);
  if (!isDrawingFormat(path)) badInput(path, "unknown output format '" + ext + "' (expected .svg, .pdf or .png)");
  writeAtomically(path, [&](const std::string& temp) {
    if (ext == "png") {
      const double k = opt.pngDpi / 72.0;
      int w = std::max(1, int(std::lround(d.width * k))), h = std::max(1, int(std::lround(d.height * k)));
      cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
      cairo_t* cr = cairo_create(s);
      cairo_scale(cr, k, k);
      paint(cr, d);
      cairo_destroy(cr);
      cairo_status_t st = cairo_surface_write_to_png(s, temp.c_str());
      cairo_surface_destroy(s);
      check(st, path);
      return;
    }
    cairo_surface_t* s;
    if (ext == "svg") {
      s = cairo_svg_surface_create(temp.c_str(), d.width, d.height);
      cairo_svg_surface_set_document_unit(s, CAIRO_SVG_UNIT_PT);
    } else {
      s = cairo_pdf_surface_create(temp.c_str(), d.width, d.height);
      // Fixed dates: the same drawing must give the same bytes.
      cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATE_DATE, "2000-01-01T00:00:00Z");
      cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_MOD_DATE, "2000-01-01T00:00:00Z");
      cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR, "VolumeFlies");
    }
    check(cairo_surface_status(s), path);
    cairo_t* cr = cairo_create(s);
    paint(cr, d);
    cairo_destroy(cr);
    cairo_surface_finish(s);
    cairo_status_t st = cairo_surface_status(s);
    cairo_surface_destroy(s);
    check(st, path);
    if (ext == "svg") {
      const std::string svg = renumberSvgSurfaces(readFileText(temp));
      std::ofstream f(temp, std::ios::binary | std::ios::trunc);
      f << svg;
      if (!f.flush()) badInput(path, "cannot write output");
    }
  });
}

}  // namespace vf
