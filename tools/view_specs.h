// The --views AZIMUTH[:ELEVATION] lists of check-visibility and
// check-contours: each view is the scene's camera with those angles.
#pragma once
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "view/camera.h"

namespace vf::cli {

// "35:15" → azimuth 35, elevation 15 on top of the scene's camera.
inline CameraSettings parseViewSpec(const std::string& spec, CameraSettings base) {
  const auto colon = spec.find(':');
  try {
    size_t used = 0;
    base.azimuthDeg = std::stod(spec.substr(0, colon), &used);
    if (used != (colon == std::string::npos ? spec.size() : colon)) throw std::invalid_argument("");
    if (colon != std::string::npos) {
      base.elevationDeg = std::stod(spec.substr(colon + 1), &used);
      if (used != spec.size() - colon - 1) throw std::invalid_argument("");
    }
  } catch (const std::exception&) {
    badInput("--views: '" + spec + "' is not AZIMUTH[:ELEVATION] in degrees, e.g. 35:15");
  }
  if (!std::isfinite(base.azimuthDeg) || !(base.elevationDeg >= -90 && base.elevationDeg <= 90))
    badInput("--views: '" + spec + "': elevation must be between -90 and 90 degrees");
  return base;
}

// "az35_el15": the view's name in outputs and file names.
inline std::string viewName(const CameraSettings& c) {
  std::ostringstream o;
  o << "az" << c.azimuthDeg << "_el" << c.elevationDeg;
  return o.str();
}

}  // namespace vf::cli
