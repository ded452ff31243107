#include "view/view.h"

#include "volume/volume.h"

namespace vf {

View makeView(const std::string& name, const CameraSettings& camera, const Page& page, const Volume& volume) {
  return View{name, page, Camera(camera, volume.windowExtent(), page.width, page.height, volume.patientRotation()),
              Light{}};
}

}  // namespace vf
