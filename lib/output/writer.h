// Writes a Drawing as SVG, PDF or PNG, chosen by extension. PDF and PNG are
// painted by Cairo; SVG is written with pugixml (output/svg_writer.cpp says
// why). Output is atomic (temporary file + rename) and reproducible: the same
// drawing gives the same bytes.
#pragma once
#include <string>

#include "core/limits.h"
#include "styles/drawing.h"

namespace vf {

struct WriteOptions {
  double pngDpi = 200.0;  // pixels per inch for PNG
  ResourceLimits limits;  // the PNG's pixels count against maxMemory
};

void writeDrawing(const Drawing& d, const std::string& path, const WriteOptions& opt = {});
// True for the extensions writeDrawing understands.
bool isDrawingFormat(const std::string& path);

// The format writers, for writeDrawing and the benchmark.
void writeSvg(const Drawing& d, const std::string& path);
void writeCairo(const Drawing& d, const std::string& path, bool pdf, const WriteOptions& opt);

}  // namespace vf
