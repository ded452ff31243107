// Writes a Drawing as SVG, PDF or PNG, chosen by extension, or as a pen
// plotter's SVG when the name ends .plot.svg (output/plot_writer.h). PDF
// and PNG are painted by Cairo; SVG is written with pugixml
// (output/svg_writer.cpp says why). Output is atomic (temporary file +
// rename) and reproducible: the same drawing gives the same bytes.
#pragma once
#include <string>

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

// The format writers, for writeDrawing and the benchmark.
void writeSvg(const Drawing& d, const std::string& path);
void writeCairo(const Drawing& d, const std::string& path, bool pdf, const WriteOptions& opt);

}  // namespace vf
