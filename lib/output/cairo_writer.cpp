// PDF and PNG through Cairo. In PDF each run of one swarm's marks is its own
// group (a form XObject): Cairo 1.16 cannot write optional-content groups,
// so a PDF editor sees one drawing group per run rather than named layers.
// Dots are zero-length round-capped strokes, one path per size class
// (output/dot_batches.h).
//
// Print details Cairo 1.16 leaves out are added to its bytes: a PNG's pHYs
// chunk (its dpi; cairo_surface_write_to_png writes none) and a PDF page's
// TrimBox (equal to the MediaBox; Cairo has no API for page boxes). Both
// are exact edits located by the file's own structure (the PNG's first
// chunk, the PDF's cross-reference table), not text searches through it.
#include <cairo-pdf.h>
#include <cairo.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/limits.h"
#include "output/dot_batches.h"
#include "output/output_file.h"
#include "output/writer.h"

namespace vf {

namespace {

void setColour(cairo_t* cr, const Colour& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

void paintMarks(cairo_t* cr, const MarkList& ml, size_t begin, size_t end) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (size_t i = begin; i < end;) {
    const Mark& m = ml.marks[i];
    setColour(cr, m.colour);
    cairo_new_path(cr);
    if (m.kind == Mark::Kind::Dot) {
      i = forEachDotBatch(ml, i, end, [&](const DotBatch& b) {
        if (!(b.diameter > 0)) return;
        setColour(cr, b.colour);
        cairo_set_line_width(cr, b.diameter);
        cairo_new_path(cr);
        for (uint32_t k : b.dots) {
          const auto& p = ml.point(ml.marks[k]);
          cairo_move_to(cr, p[0], p[1]);
          cairo_close_path(cr);
        }
        cairo_stroke(cr);
      });
      continue;
    }
    const auto& p0 = ml.point(m);
    cairo_move_to(cr, p0[0], p0[1]);
    for (size_t k = 1; k < m.count; ++k) cairo_line_to(cr, ml.point(m, k)[0], ml.point(m, k)[1]);
    if (m.kind == Mark::Kind::Fill) {
      cairo_close_path(cr);
      cairo_fill(cr);
    } else {
      cairo_set_line_width(cr, m.size);
      cairo_stroke(cr);
    }
    ++i;
  }
}

// Annotations over everything, unclipped: the scale bar, legend and labels
// may sit in the margins.
void paintAnnotations(cairo_t* cr, const Drawing& d) {
  if (d.annotations.empty()) return;
  cairo_reset_clip(cr);
  cairo_select_font_face(cr, kAnnotationFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  for (const AnnotationGroup& g : d.annotations) {
    paintMarks(cr, g.marks, 0, g.marks.size());
    for (const TextMark& t : g.texts) {
      cairo_set_font_size(cr, t.size);
      cairo_text_extents_t ext;
      cairo_text_extents(cr, t.text.c_str(), &ext);
      const double shift = t.anchor == TextMark::Anchor::Start ? 0.0
                           : t.anchor == TextMark::Anchor::Middle ? 0.5 * ext.x_advance
                                                                  : ext.x_advance;
      setColour(cr, t.colour);
      cairo_move_to(cr, t.at[0] - shift, t.at[1]);
      cairo_show_text(cr, t.text.c_str());
      cairo_new_path(cr);
    }
  }
}

void paint(cairo_t* cr, const Drawing& d, bool groups) {
  if (d.background.a > 0) {
    setColour(cr, d.background);
    cairo_paint(cr);
  }
  cairo_rectangle(cr, d.clip.x, d.clip.y, d.clip.width, d.clip.height);
  cairo_clip(cr);
  for (const auto& run : d.runs()) {
    if (groups) cairo_push_group(cr);
    paintMarks(cr, d.marks, run.begin, run.end);
    if (groups) {
      cairo_pop_group_to_source(cr);
      cairo_paint(cr);
    }
  }
  paintAnnotations(cr, d);
}

void check(cairo_status_t st, const std::string& path) {
  if (st != CAIRO_STATUS_SUCCESS)
    badInput(path, std::string("cannot write output: ") + cairo_status_to_string(st));
}

// The drawing painted into an ARGB32 image at opt.pngDpi; `name` is what
// messages about its size name.
cairo_surface_t* paintImage(const Drawing& d, const WriteOptions& opt, const std::string& name) {
  const double k = opt.pngDpi / 72.0;
  const double side = std::max(d.width, d.height) * k;
  if (!(side <= 30000)) badInput(name, "PNG would be " + std::to_string(long(side)) + " pixels wide (at most 30000): lower dpi");
  int w = std::max(1, int(std::lround(d.width * k))), h = std::max(1, int(std::lround(d.height * k)));
  opt.limits.checkMemory(name + ": PNG of " + std::to_string(w) + "x" + std::to_string(h) + " pixels", 4.0 * w * h,
                         "a lower [output] dpi");
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    const cairo_status_t st = cairo_surface_status(s);
    cairo_surface_destroy(s);
    check(st, name);
  }
  cairo_t* cr = cairo_create(s);
  cairo_scale(cr, k, k);
  paint(cr, d, false);
  cairo_destroy(cr);
  cairo_surface_flush(s);
  return s;
}

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void putBig32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(char((v >> shift) & 0xff));
}

// pHYs right after IHDR (where the PNG specification allows it: before
// IDAT): `dpi` as pixels per metre on both axes, unit 1 = metre.
void insertPhys(std::string& png, double dpi, const std::string& name) {
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  // Signature (8), IHDR length (4) = 13, "IHDR", 13 data bytes, CRC (4).
  if (png.size() < 33 || png.compare(0, 8, kSignature, 8) != 0 || png.compare(8, 8, std::string("\0\0\0\x0dIHDR", 8)) != 0)
    internalError(name + ": Cairo's PNG does not start with IHDR");
  const uint32_t ppm = uint32_t(std::lround(dpi / 0.0254));
  std::string chunk;
  putBig32(chunk, 9);
  chunk += "pHYs";
  putBig32(chunk, ppm);
  putBig32(chunk, ppm);
  chunk.push_back(char(1));
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(chunk.data() + 4), uInt(chunk.size() - 4));
  putBig32(chunk, uint32_t(crc));
  png.insert(33, chunk);
}

bool isPdfDelimiter(char c) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '/' || c == '<' || c == '>' ||
         c == '[' || c == ']' || c == '(' || c == ')' || c == '%' || c == '\0';
}

// Every page object of `pdf` (found through the cross-reference table, so
// no stream is ever searched) gets `/TrimBox [...]` equal to its MediaBox,
// and the table and startxref are moved to match. Returns false, leaving
// `pdf` as it was, when the file is not laid out as Cairo 1.16 writes it
// (one classic xref table, page dictionaries with their own MediaBox).
bool addTrimBoxes(std::string& pdf) {
  const size_t sx = pdf.rfind("startxref");
  if (sx == std::string::npos) return false;
  size_t at = sx + 9;
  while (at < pdf.size() && (pdf[at] == '\n' || pdf[at] == '\r' || pdf[at] == ' ')) ++at;
  const size_t numBegin = at;
  while (at < pdf.size() && std::isdigit(static_cast<unsigned char>(pdf[at]))) ++at;
  if (at == numBegin || at - numBegin > 15) return false;
  const size_t xref = std::stoul(pdf.substr(numBegin, at - numBegin));
  const size_t numEnd = at;
  if (xref >= sx || pdf.compare(xref, 4, "xref") != 0) return false;
  // Subsections "first count" of 20-byte entries "oooooooooo ggggg n\r\n".
  std::vector<size_t> entries;  // positions of in-use entries' offsets
  size_t pos = xref + 4;
  auto skipSpace = [&] { while (pos < sx && (pdf[pos] == '\n' || pdf[pos] == '\r' || pdf[pos] == ' ')) ++pos; };
  auto number = [&](size_t& v) {
    const size_t b = pos;
    while (pos < sx && std::isdigit(static_cast<unsigned char>(pdf[pos]))) ++pos;
    if (pos == b || pos - b > 15) return false;
    v = std::stoul(pdf.substr(b, pos - b));
    return true;
  };
  for (;;) {
    skipSpace();
    if (pdf.compare(pos, 7, "trailer") == 0) break;
    size_t first = 0, count = 0;
    if (!number(first)) return false;
    skipSpace();
    if (!number(count)) return false;
    while (pos < sx && (pdf[pos] == ' ' || pdf[pos] == '\r')) ++pos;
    if (pos >= sx || pdf[pos] != '\n') return false;
    ++pos;
    if (pos + 20 * count > sx) return false;
    for (size_t k = 0; k < count; ++k, pos += 20) {
      for (size_t j = 0; j < 10; ++j)
        if (!std::isdigit(static_cast<unsigned char>(pdf[pos + j]))) return false;
      const char use = pdf[pos + 17];
      if (use == 'n') entries.push_back(pos);
      else if (use != 'f') return false;
    }
  }
  std::vector<std::pair<size_t, std::string>> inserts;  // sorted by position below
  for (size_t e : entries) {
    const size_t obj = std::stoul(pdf.substr(e, 10));
    if (obj >= xref) return false;
    const size_t end = pdf.find("endobj", obj);
    if (end == std::string::npos || end > xref) return false;
    const size_t head = pdf.find("obj", obj);
    if (head == std::string::npos || head > obj + 24) return false;
    size_t q = head + 3;
    while (q < end && (pdf[q] == ' ' || pdf[q] == '\n' || pdf[q] == '\r')) ++q;
    if (pdf.compare(q, 2, "<<") != 0) continue;
    q += 2;
    while (q < end && (pdf[q] == ' ' || pdf[q] == '\n' || pdf[q] == '\r')) ++q;
    if (pdf.compare(q, 11, "/Type /Page") != 0 || q + 11 >= end || !isPdfDelimiter(pdf[q + 11])) continue;
    // A page: no stream, so the object is its dictionary's text.
    const size_t mb = pdf.find("/MediaBox", q);
    if (mb == std::string::npos || mb > end) return false;
    const size_t open = pdf.find('[', mb), close = pdf.find(']', mb);
    if (open == std::string::npos || close == std::string::npos || open > close || close > end) return false;
    if (pdf.find("/TrimBox", q) < end) return false;
    inserts.emplace_back(close + 1, "\n   /TrimBox " + pdf.substr(open, close + 1 - open));
  }
  if (inserts.empty()) return false;
  std::sort(inserts.begin(), inserts.end());
  auto moved = [&](size_t old) {
    size_t shift = 0;
    for (const auto& in : inserts)
      if (in.first <= old) shift += in.second.size();
    return old + shift;
  };
  // Offsets are rewritten in place (same width), then the text inserted
  // back to front so earlier positions stay valid.
  for (size_t e : entries) {
    char digits[11];
    std::snprintf(digits, sizeof digits, "%010zu", moved(std::stoul(pdf.substr(e, 10))));
    pdf.replace(e, 10, digits, 10);
  }
  pdf.replace(numBegin, numEnd - numBegin, std::to_string(moved(xref)));
  for (auto it = inserts.rbegin(); it != inserts.rend(); ++it) pdf.insert(it->first, it->second);
  return true;
}

}  // namespace

std::string pngBytes(const Drawing& d, const WriteOptions& opt, const std::string& name) {
  cairo_surface_t* s = paintImage(d, opt, name);
  std::string bytes;
  const cairo_status_t st = cairo_surface_write_to_png_stream(s, appendBytes, &bytes);
  cairo_surface_destroy(s);
  check(st, name);
  insertPhys(bytes, opt.pngDpi, name);
  return bytes;
}

std::string pdfBytes(const Drawing& d, const std::string& name) {
  std::string bytes;
  cairo_surface_t* s = cairo_pdf_surface_create_for_stream(appendBytes, &bytes, d.width, d.height);
  // Fixed dates: the same drawing must give the same bytes.
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATE_DATE, "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_MOD_DATE, "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR, "VolumeFlies");
  check(cairo_surface_status(s), name);
  cairo_t* cr = cairo_create(s);
  paint(cr, d, true);
  cairo_destroy(cr);
  cairo_surface_finish(s);
  cairo_status_t st = cairo_surface_status(s);
  cairo_surface_destroy(s);
  check(st, name);
  addTrimBoxes(bytes);  // the page's TrimBox = its MediaBox, where the layout is Cairo 1.16's
  return bytes;
}

RgbaImage rgbaImage(const Drawing& d, const WriteOptions& opt, const std::string& name) {
  cairo_surface_t* s = paintImage(d, opt, name);
  RgbaImage img;
  img.width = cairo_image_surface_get_width(s);
  img.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  img.rgba.resize(size_t(img.width) * size_t(img.height) * 4);
  // Cairo keeps native-endian 0xAARRGGBB words with premultiplied colour;
  // arrays and PNG files hold straight R, G, B, A bytes, as cairo's own PNG
  // writer un-premultiplies them (rounding to nearest).
  for (int y = 0; y < img.height; ++y) {
    const uint32_t* row = reinterpret_cast<const uint32_t*>(data + size_t(y) * size_t(stride));
    uint8_t* out = img.rgba.data() + size_t(y) * size_t(img.width) * 4;
    for (int x = 0; x < img.width; ++x, out += 4) {
      const uint32_t p = row[x];
      const uint32_t a = p >> 24;
      uint32_t c[3] = {(p >> 16) & 0xff, (p >> 8) & 0xff, p & 0xff};
      for (int i = 0; i < 3; ++i) out[i] = a == 0 ? 0 : uint8_t((c[i] * 255 + a / 2) / a);
      out[3] = uint8_t(a);
    }
  }
  cairo_surface_destroy(s);
  return img;
}

void writeCairo(const Drawing& d, const std::string& path, bool pdf, const WriteOptions& opt) {
  if (pdf) {
    writeOutputBytes(path, pdfBytes(d, path));
    return;
  }
  writeOutputBytes(path, pngBytes(d, opt, path));
}

}  // namespace vf
