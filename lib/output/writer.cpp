#include "output/writer.h"

#include <algorithm>
#include <cctype>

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
