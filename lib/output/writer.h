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
// The PNG's pixels at opt.pngDpi: rows top to bottom, straight (not
// premultiplied) R, G, B, A bytes, what the PNG file decodes to.
struct RgbaImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};
RgbaImage rgbaImage(const Drawing& d, const WriteOptions& opt, const std::string& name);

// The format writers, for writeDrawing and the benchmark.
void writeSvg(const Drawing& d, const std::string& path);
void writeCairo(const Drawing& d, const std::string& path, bool pdf, const WriteOptions& opt);

}  // namespace vf
