// Annotation text as single-stroke Hershey glyphs (issue 33 §4;
// docs/plotter.md): what the plotter file draws instead of a font's filled
// outlines, at the size and place the SVG puts its <text>.
//
// The font is the Hershey "futural" (Futura Light, one stroke per line) from
// Debian's hershey-fonts-data, read with libhersheyfont. Its scale makes the
// capitals as tall as DejaVu Sans's (the SVG's kAnnotationFont) at the same
// font size: cap height 21 font units = 0.729 em, so one unit is
// 0.729 / 21 em. Advances then come out about 5 % wider than DejaVu Sans
// (measured on the legend and label words; "50 mm" 7 %); the space, 0.55 em
// in futural, is narrowed to DejaVu Sans's 0.318 em. Anchors as in SVG: the
// baseline's start, middle or end of the whole advance. Text is UTF-8; what
// the font lacks (anything outside printable ASCII, and invalid bytes)
// becomes '?', one per character.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "styles/drawing.h"

namespace vf {

class StrokeFont {
 public:
  // Loads futural.jhf from `dir`; unavailable (no strokes) when the file or
  // the library is missing.
  explicit StrokeFont(const std::string& dir = kDefaultDir);
  ~StrokeFont();
  StrokeFont(const StrokeFont&) = delete;
  StrokeFont& operator=(const StrokeFont&) = delete;

  static constexpr const char* kDefaultDir = "/usr/share/hershey-fonts";
  static constexpr const char* kName = "futural";
  static constexpr double kEmPerUnit = 0.729 / 21.0;  // DejaVu Sans cap height / futural's
  static constexpr double kSpaceEm = 0.318;           // DejaVu Sans's space advance

  bool available() const { return font_ != nullptr; }

  // The text's strokes in page points (y down), each a polyline of two
  // points or more; empty when unavailable. `replaced` (if given) counts the
  // characters drawn as '?'.
  std::vector<std::vector<PagePoint>> strokes(const TextMark& t, size_t* replaced = nullptr) const;

  // The characters `text` is drawn with: each UTF-8 character the font has,
  // '?' for the others.
  std::string drawnText(const std::string& text, size_t* replaced = nullptr) const;

  // The advance of `text` (as drawnText gives it) at `size` points.
  double advance(const std::string& drawn, double size) const;

 private:
  struct Font;
  std::unique_ptr<Font> font_;
};

}  // namespace vf
