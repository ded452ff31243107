// A view: the camera, the light and the page that every per-view stage takes
// (visibility now; stipple shading, hatch visibility and contours later).
// Per-view results such as visibility labels are computed from a View and
// the swarms, and never stored in the swarms, so one scene can render several
// views (a turntable) from the same flies.
#pragma once
#include <algorithm>
#include <string>

#include "drawing/colour.h"
#include "render/camera.h"

namespace vf {

class Volume;

// The page the view is drawn on, in points (1/72 inch), and the PNG
// resolution that per-view raster stages tie their defaults to.
struct Page {
  double width = 425.2, height = 425.2;
  double dpi = 200.0;
  Colour background{1, 1, 1, 1};
  double pixelsAcross() const { return std::max(width, height) * dpi / 72.0; }
};

// Where the light comes from. The default is the thesis's: a light at the
// eye, so the brightest surface faces the viewer. A fixed direction is given
// in window axes, pointing towards the light.
struct Light {
  bool atEye = true;
  Vec3d direction{0, 0, 1};
  Vec3d towards(const Camera& cam, const Vec3d& p) const { return atEye ? cam.toEye(p) : direction; }
};

struct View {
  std::string name;
  Page page;
  Camera camera;
  Light light;
};

// The camera framed on the volume's window and oriented in its patient frame.
View makeView(const std::string& name, const CameraSettings& camera, const Page& page, const Volume& volume);

}  // namespace vf
