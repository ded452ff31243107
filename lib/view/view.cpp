#include "view/view.h"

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

}  // namespace vf
