// Writes a Drawing as SVG, PDF or PNG through Cairo, chosen by extension.
// Output is atomic (temporary file + rename) and reproducible: PDF metadata
// dates are fixed so the same drawing gives the same bytes.
#pragma once
#include <string>

#include "drawing/drawing.h"

namespace vf {

struct WriteOptions {
  double pngDpi = 200.0;  // pixels per inch for PNG
};

void writeDrawing(const Drawing& d, const std::string& path, const WriteOptions& opt = {});
// True for the extensions writeDrawing understands.
bool isDrawingFormat(const std::string& path);

}  // namespace vf
