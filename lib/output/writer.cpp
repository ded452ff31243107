#include "output/writer.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.h"

namespace vf {

namespace {

std::string extensionOf(const std::string& path) {
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace

Colour greyOf(const Colour& c) {
  auto linear = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double y = 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
  double v = y <= 0.0031308 ? 12.92 * y : 1.055 * std::pow(y, 1.0 / 2.4) - 0.055;
  v = std::clamp(v, 0.0, 1.0);
  // A grey in is the same grey out, exactly (no round trip drift).
  if (c.r == c.g && c.g == c.b) v = std::clamp(c.r, 0.0, 1.0);
  return {v, v, v, c.a};
}

void toGrey(Drawing& d) {
  d.background = greyOf(d.background);
  for (Mark& m : d.marks.marks) m.colour = greyOf(m.colour);
  for (AnnotationGroup& g : d.annotations) {
    for (Mark& m : g.marks.marks) m.colour = greyOf(m.colour);
    for (TextMark& t : g.texts) t.colour = greyOf(t.colour);
  }
}

bool isPlotterFile(const std::string& path) {
  const std::string suffix = ".plot.svg";
  if (path.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

bool isDrawingFormat(const std::string& path) {
  const std::string e = extensionOf(path);
  return e == "svg" || e == "pdf" || e == "png";
}

void writeDrawing(const Drawing& d, const std::string& path, const WriteOptions& opt) {
  const std::string ext = extensionOf(path);
  if (!isDrawingFormat(path)) badInput(path, "unknown output format '" + ext + "' (expected .svg, .pdf or .png)");
  if (isPlotterFile(path)) writePlotterSvg(d, path, opt.plot, opt.plotStats);
  else if (ext == "svg") writeSvg(d, path);
  else writeCairo(d, path, ext == "pdf", opt);
}

}  // namespace vf
