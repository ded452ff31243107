// Writes a Drawing as SVG, PDF or PNG, chosen by extension, or as a pen
// plotter's SVG when the name ends .plot.svg (output/plot_writer.h). PDF
// and PNG are painted by Cairo; SVG is written with pugixml
// (output/svg_writer.cpp says why). Output is atomic (temporary file +
// rename) and reproducible: the same drawing gives the same bytes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/limits.h"
#include "output/plot_writer.h"
#include "styles/drawing.h"

namespace vf {

struct WriteOptions {
  double pngDpi = 200.0;  // pixels per inch for PNG
  ResourceLimits limits;  // the PNG's pixels count against maxMemory
  PlotOptions plot;       // for a plotter file (name ending .plot.svg)
  PlotStats* plotStats = nullptr;  // filled when a plotter file is written
};

void writeDrawing(const Drawing& d, const std::string& path, const WriteOptions& opt = {});
// True for the extensions writeDrawing understands (.plot.svg is an .svg).
bool isDrawingFormat(const std::string& path);
// "x.plot.svg", any case: a pen plotter's file.
bool isPlotterFile(const std::string& path);

// The same bytes the files get, in memory (the Python module's render):
// `name` is what a message names.
std::string svgText(const Drawing& d);
std::string pdfBytes(const Drawing& d, const std::string& name);
// The PNG file's bytes at opt.pngDpi, with a pHYs chunk recording it
// (pixels per metre = round(dpi / 0.0254), unit metre).
std::string pngBytes(const Drawing& d, const WriteOptions& opt, const std::string& name);
// The PNG's pixels at opt.pngDpi: rows top to bottom, straight (not
// premultiplied) R, G, B, A bytes, what the PNG file decodes to.
struct RgbaImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};
RgbaImage rgbaImage(const Drawing& d, const WriteOptions& opt, const std::string& name);

// [output] grey = true: every colour of `d` (marks, annotation marks and
// text, the background) replaced by its luminance, alpha kept, so every
// format (SVG, PDF, PNG, plotter file) is drawn in grey inks only. The
// luminance is CIE Y with the Rec. 709 / sRGB primaries, on linear light:
// Y = 0.2126 R + 0.7152 G + 0.0722 B of the sRGB-decoded channels, encoded
// back to sRGB (so a grey keeps its value and lightness is kept, not luma).
Colour greyOf(const Colour& c);
void toGrey(Drawing& d);

// The format writers, for writeDrawing and the benchmark.
void writeSvg(const Drawing& d, const std::string& path);
void writeCairo(const Drawing& d, const std::string& path, bool pdf, const WriteOptions& opt);

}  // namespace vf
