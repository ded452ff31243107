// The `direction` parameter LinkHatches and DistributeLinks share, read in
// their constructors and resolved against the volume into the plain
// linking::DirectionSource the algorithms in surface/hatch_links.h take.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/registry.h"
#include "surface/hatch_links.h"
#include "volume/volume.h"

namespace vf::linking {

// The `direction` parameter of LinkHatches and DistributeLinks: "field",
// "x"/"y"/"z" or [x, y, z] in patient axes.
struct DirectionParam {
  std::vector<double> vec;
  bool field = false;

  void read(Params& p, const BuildContext& c, const std::string& help) {
    const std::string t = p.getTextOrNumbers("direction", "z", 3, vec, "\"field\", \"x\", \"y\", \"z\" or [x, y, z]", help);
    if (c.documenting) return;
    if (t == "field") {
      field = true;
    } else if (t == "x" || t == "y" || t == "z") {
      vec = {t == "x" ? 1.0 : 0.0, t == "y" ? 1.0 : 0.0, t == "z" ? 1.0 : 0.0};
    } else if (!t.empty()) {
      p.fail("direction", "'direction' must be \"field\", \"x\", \"y\", \"z\" or [x, y, z], got \"" + t + "\"");
    } else {
      const double len = std::sqrt(vec[0] * vec[0] + vec[1] * vec[1] + vec[2] * vec[2]);
      if (!(len > 1e-9) || !std::isfinite(len)) p.fail("direction", "'direction' must be a non-zero vector");
    }
  }

  linking::DirectionSource resolve(const Volume& v) const {
    linking::DirectionSource s;
    s.useField = field;
    if (!field) {
      Vec3d d(vec[0], vec[1], vec[2]);
      d = v.patientRotation().transpose() * d;  // patient axes into window axes, as Hatch
      s.preferred = d / d.length();
    }
    return s;
  }
};

}  // namespace vf::linking
