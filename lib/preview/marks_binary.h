// The current picture's marks as a compact binary (GET /api/marks.bin), for
// the page to draw on a canvas while the camera moves (issue §1: a drag that
// follows the hand) instead of parsing and painting tens of thousands of SVG
// dots. Each point keeps its depth, and the header holds the camera, so the
// page can turn the marks itself, between server answers, to the camera the
// pointer asks for; the exact SVG replaces them when the motion stops.
//
// Little-endian; offsets in bytes:
//   0    "VFMK"
//   4    u32 version (1)
//   8    u32 marks M
//   12   u32 points P
//   16   u32 flags: bit 0 perspective
//   20   u32 0
//   24   f64 page width, height: the drawing's size (the SVG's viewBox), points
//   40   f64 printable box x, y, width, height (the camera's page inside it)
//   72   f64 scale: page points per window unit at the pivot's depth
//   80   f64 distance: from the eye to the camera's target along the view
//   88   f64 pivot x, y, depth: the data's window centre, about which the
//            camera orbits, in drawing coordinates and view depth
//   112  f64 azimuth, elevation, roll (degrees), zoom: the camera drawn
//   144  f64 background r, g, b, a (0-1)
//   176  f32 size[M]      dot radius or stroke width, points
//        f32 depth[M]     along the view direction from the eye (larger = farther)
//        u32 rgba[M]      colour, bytes r, g, b, a
//        u32 kindCount[M] kind (0 dot, 1 stroke, 2 fill) | point count << 2
//        f32 xy[2P]       the marks' points in mark order, drawing coordinates
// Annotations (scale bar, legend, labels) are not included: they stay put
// while the camera moves, and come back with the SVG.
#pragma once
#include <string>

#include "styles/drawing.h"
#include "view/view.h"

namespace vf {

constexpr size_t kMarksHeaderBytes = 176;

// `centre` is the data window's centre (window units), the orbit's pivot.
std::string marksBinary(const Drawing& d, const View& view, const Vec3d& centre);

}  // namespace vf
