// A view: the camera, the light and the page that every per-view stage takes
// (visibility, stipple shading; hatch visibility and contours later).
// Per-view results such as visibility labels are computed from a View and
// the swarms, and never stored in the swarms, so one scene can render several
// views (a turntable) from the same flies.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "core/page.h"
#include "view/camera.h"

namespace vf {

class Volume;
struct Swarm;

// Where the light comes from, as the scene says it ([light]).
struct LightSettings {
  // Unit vectors towards the lights; empty = one light at the eye (thesis 5.2).
  std::vector<Vec3d> directions;
  bool inCamera = true;          // directions in camera axes (x right, y up, z to the viewer), else patient LPS
  std::vector<double> weights;   // per direction; empty = equal, summing to 1
  bool twoSided = false;         // |n·l| instead of max(n·l, 0)
};

// The lighting of one view, with directions resolved into window axes.
// L = min(1, sum_k w_k g(n·l_k)), g(x) = max(x, 0), or |x| when two-sided
// (thesis eq 5.5 for a single light at the eye).
struct Lighting {
  struct Source {
    bool atEye = true;
    Vec3d direction{0, 0, 1};  // window axes, towards the light
    double weight = 1.0;
  };
  std::vector<Source> sources{Source{}};
  bool twoSided = false;

  double diffuse(const Vec3d& n, const Vec3d& p, const Camera& cam) const {
    double sum = 0.0;
    for (const auto& s : sources) {
      const double c = n.dot(s.atEye ? cam.toEye(p) : s.direction);
      sum += s.weight * (twoSided ? std::abs(c) : std::max(c, 0.0));
    }
    return std::min(sum, 1.0);
  }
};

struct View {
  std::string name;
  Page page;
  Camera camera;  // its page is the printable box, origin at the box's corner
  Lighting light;
};

// The camera framed on the volume's window and oriented in its patient frame.
View makeView(const std::string& name, const CameraSettings& camera, const Page& page, const Volume& volume,
              const LightSettings& light = {});
// Moves and scales the camera so the flies' projected bounding box fills
// the printable page (2 % kept free for the marks' own size), times the
// camera's zoom: [camera] frame = "drawing". No flies: unchanged.
// maxFactor caps the scale factor (a turntable keeps one scale for all
// frames: the smallest drawingFitFactor of any).
void fitToDrawing(View& view, const std::vector<const Swarm*>& swarms,
                  double maxFactor = std::numeric_limits<double>::infinity());
// The page box (points) of the flies in front of the camera; x0 > x1 when
// there are none.
struct FlyBox {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};
FlyBox projectedFlyBox(const Camera& cam, const std::vector<const Swarm*>& swarms);
// The scale factor fitToDrawing would apply; 0 with no flies in front.
double drawingFitFactor(const View& view, const std::vector<const Swarm*>& swarms);
// The lights of `s` for this camera (window axes).
Lighting resolveLighting(const LightSettings& s, const Camera& cam, const Volume& volume);

}  // namespace vf
