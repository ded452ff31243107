#include "preview/tiled_svg.h"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace vf {

namespace {

// Splits d = "M x yh0M x yh0..." into its dots' [begin, end) offsets and
// centres; false when d holds anything else.
struct Dot {
  size_t begin, end;
  double x, y;
};

bool dotsOf(const char* d, size_t n, std::vector<Dot>& out) {
  out.clear();
  size_t i = 0;
  while (i < n) {
    if (d[i] != 'M') return false;
    char* end = nullptr;
    const double x = std::strtod(d + i + 1, &end);
    if (end == d + i + 1 || size_t(end - d) >= n || *end != ' ') return false;
    const char* ys = end + 1;
    const double y = std::strtod(ys, &end);
    if (end == ys || size_t(end - d) + 2 > n || end[0] != 'h' || end[1] != '0') return false;
    const size_t next = size_t(end - d) + 2;
    out.push_back({i, next, x, y});
    i = next;
  }
  return !out.empty();
}

}  // namespace

std::string tiledSvg(const std::string& svg, double width, double height, int grid, size_t minDots) {
  const char* open = "<path d=\"";
  const size_t openLen = 9;
  std::string out;
  out.reserve(svg.size() + svg.size() / 16);
  std::vector<Dot> dots;
  std::vector<std::vector<size_t>> cells(size_t(grid) * size_t(grid));
  size_t at = 0;
  while (true) {
    const size_t p = svg.find(open, at);
    if (p == std::string::npos) break;
    const size_t d0 = p + openLen, d1 = svg.find('"', d0), close = d1 == std::string::npos ? d1 : svg.find("/>", d1);
    if (close == std::string::npos) break;
    out.append(svg, at, p - at);
    at = close + 2;
    if (!(width > 0 && height > 0) || !dotsOf(svg.data() + d0, d1 - d0, dots) || dots.size() < minDots) {
      out.append(svg, p, at - p);
      continue;
    }
    for (auto& c : cells) c.clear();
    for (size_t k = 0; k < dots.size(); ++k) {
      const int cx = std::clamp(int(dots[k].x / width * grid), 0, grid - 1);
      const int cy = std::clamp(int(dots[k].y / height * grid), 0, grid - 1);
      cells[size_t(cy) * size_t(grid) + size_t(cx)].push_back(k);
    }
    bool first = true;
    for (const auto& c : cells) {
      if (c.empty()) continue;
      if (!first) out += '\n';
      first = false;
      out.append(open, openLen);
      for (size_t k : c) out.append(svg, d0 + dots[k].begin, dots[k].end - dots[k].begin);
      out.append(svg, d1, at - d1);  // the closing quote, the other attributes, "/>"
    }
  }
  out.append(svg, at, std::string::npos);
  return out;
}

}  // namespace vf
