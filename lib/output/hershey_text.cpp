// Hershey glyphs for the plotter's text. libhersheyfont gives each ASCII
// character's polylines with x from the glyph's left edge and y up from the
// baseline, in font units, and its advance; they are copied out here so the
// C structure is freed at once.
#include "output/hershey_text.h"

#include <array>
#include <cmath>
#include <filesystem>

#ifdef VF_HAVE_HERSHEY
extern "C" {
#include <hersheyfont.h>
}
#endif

namespace vf {

struct StrokeFont::Font {
  struct Glyph {
    bool present = false;
    double advance = 0;  // font units
    std::vector<std::vector<std::array<double, 2>>> paths;
  };
  std::array<Glyph, 128> glyphs;
};

StrokeFont::StrokeFont(const std::string& dir) {
#ifdef VF_HAVE_HERSHEY
  const std::string file = dir + "/" + kName + ".jhf";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return;
  hershey_font* hf = hershey_jhf_font_load(file.c_str());
  if (!hf) return;
  auto f = std::make_unique<Font>();
  for (int c = 32; c < 127; ++c) {
    const hershey_glyph* g = hershey_font_glyph(hf, static_cast<unsigned char>(c));
    if (!g || g->width == 0) continue;
    Font::Glyph& out = f->glyphs[size_t(c)];
    out.present = true;
    out.advance = g->width;
    for (const hershey_path* p = g->paths; p; p = p->next) {
      if (p->nverts < 2) continue;
      auto& line = out.paths.emplace_back();
      for (unsigned k = 0; k < p->nverts; ++k) line.push_back({double(p->verts[k].x), double(p->verts[k].y)});
    }
  }
  hershey_font_free(hf);
  if (f->glyphs[size_t('?')].present) {
    f->glyphs[size_t(' ')].present = true;
    f->glyphs[size_t(' ')].advance = kSpaceEm / kEmPerUnit;
    font_ = std::move(f);
  }
#else
  (void)dir;
#endif
}

StrokeFont::~StrokeFont() = default;

std::string StrokeFont::drawnText(const std::string& text, size_t* replaced) const {
  std::string out;
  size_t missing = 0;
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    // One UTF-8 character: its lead byte says how many continuation bytes
    // follow; a stray or cut-short sequence is one character per byte.
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool valid = len > 0 && i + len <= text.size();
    for (size_t k = 1; valid && k < len; ++k) valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!valid) len = 1;
    if (valid && len == 1 && font_ && font_->glyphs[c].present) {
      out += char(c);
    } else {
      out += '?';
      ++missing;
    }
    i += len;
  }
  if (replaced) *replaced += missing;
  return out;
}

double StrokeFont::advance(const std::string& drawn, double size) const {
  if (!font_) return 0;
  double units = 0;
  for (char c : drawn) units += font_->glyphs[static_cast<unsigned char>(c) & 0x7F].advance;
  return units * kEmPerUnit * size;
}

std::vector<std::vector<PagePoint>> StrokeFont::strokes(const TextMark& t, size_t* replaced) const {
  std::vector<std::vector<PagePoint>> out;
  if (!font_ || !(t.size > 0) || !std::isfinite(t.size)) return out;
  const std::string drawn = drawnText(t.text, replaced);
  const double unit = kEmPerUnit * t.size;  // points per font unit
  const double width = advance(drawn, t.size);
  double x = t.at[0];
  if (t.anchor == TextMark::Anchor::Middle) x -= 0.5 * width;
  else if (t.anchor == TextMark::Anchor::End) x -= width;
  const double y = t.at[1];
  for (char c : drawn) {
    const Font::Glyph& g = font_->glyphs[static_cast<unsigned char>(c) & 0x7F];
    for (const auto& line : g.paths) {
      auto& pts = out.emplace_back();
      for (const auto& v : line) pts.push_back({float(x + v[0] * unit), float(y - v[1] * unit)});
    }
    x += g.advance * unit;
  }
  return out;
}

}  // namespace vf
