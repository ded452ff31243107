// The picture as the page shows it (GET /api/view-tiled.svg): the exact SVG
// (/api/view.svg, the bytes Export writes) with every long <path> of dots
// split by place into a grid of paths, each with the same attributes.
// Chromium paints a picture tile by tile, and each tile replays every
// element that crosses it: with one path per dot size spanning the whole
// page, every tile strokes every dot. Split, a tile draws about the dots
// near it, and the demo's 47,000 dots paint in 0.07 s instead of 0.18 s
// (headless Chromium, 2 cores). The marks, their attributes and the paint
// order of different sizes and colours are unchanged; dots of one path are
// of one size and colour, so their order among themselves does not show.
#pragma once
#include <cstddef>
#include <string>

namespace vf {

// `width`, `height`: the SVG's viewBox size. Anything not a path of dots
// as svgText writes them ("M x yh0" repeated), or of fewer than `minDots`
// (too few to gain from it), is copied as it is.
std::string tiledSvg(const std::string& svg, double width, double height, int grid = 12, size_t minDots = 256);

}  // namespace vf
