#include "view/view.h"

#include <algorithm>

#include "particles/swarm.h"

#include "volume/volume.h"

namespace vf {

Lighting resolveLighting(const LightSettings& s, const Camera& cam, const Volume& volume) {
  Lighting l;
  l.twoSided = s.twoSided;
  if (s.directions.empty()) return l;
  l.sources.clear();
  const openvdb::math::Mat3d toWindow = volume.patientRotation().transpose();
  for (size_t k = 0; k < s.directions.size(); ++k) {
    const Vec3d& d = s.directions[k];
    Lighting::Source src;
    src.atEye = false;
    src.direction = s.inCamera ? cam.right() * d.x() + cam.up() * d.y() - cam.forward() * d.z() : toWindow * d;
    src.direction.normalize();
    src.weight = s.weights.empty() ? 1.0 / double(s.directions.size()) : s.weights[k];
    l.sources.push_back(src);
  }
  return l;
}

View makeView(const std::string& name, const CameraSettings& camera, const Page& page, const Volume& volume,
              const LightSettings& light) {
  const PageBox box = page.printable();
  Camera cam(camera, volume.windowExtent(), box.width, box.height, volume.patientRotation());
  return View{name, page, cam, resolveLighting(light, cam, volume)};
}

namespace {

// The page centre and scale factor that fit the flies' projected box; false
// when there is nothing to fit.
bool drawingFit(const View& view, const std::vector<const Swarm*>& swarms, double& cx, double& cy, double& factor) {
  const FlyBox b = projectedFlyBox(view.camera, swarms);
  const double x0 = b.x0, y0 = b.y0, x1 = b.x1, y1 = b.y1;
  if (!(x1 > x0) && !(y1 > y0)) return false;
  const double w = view.camera.pageWidth(), h = view.camera.pageHeight();
  const double fit = 0.98 * std::min(x1 > x0 ? w / (x1 - x0) : 1e300, y1 > y0 ? h / (y1 - y0) : 1e300);
  cx = 0.5 * (x0 + x1);
  cy = 0.5 * (y0 + y1);
  factor = fit * view.camera.settings().zoom;
  return true;
}

}  // namespace

FlyBox projectedFlyBox(const Camera& cam, const std::vector<const Swarm*>& swarms) {
  FlyBox b;
  for (const Swarm* s : swarms)
    for (const Vec3f& p : s->position) {
      const Camera::Projected q = cam.project(Vec3d(p));
      if (!q.inFront) continue;
      b.x0 = std::min(b.x0, q.x);
      b.x1 = std::max(b.x1, q.x);
      b.y0 = std::min(b.y0, q.y);
      b.y1 = std::max(b.y1, q.y);
    }
  return b;
}

double drawingFitFactor(const View& view, const std::vector<const Swarm*>& swarms) {
  double cx, cy, factor;
  return drawingFit(view, swarms, cx, cy, factor) ? factor : 0.0;
}

void fitToDrawing(View& view, const std::vector<const Swarm*>& swarms, double maxFactor) {
  double cx, cy, factor;
  if (!drawingFit(view, swarms, cx, cy, factor)) return;
  view.camera.reframe(cx, cy, std::min(factor, maxFactor));
}

}  // namespace vf
