// The tone parameters both stipple visualisers read (StippleScaled,
// StippleDensity), in one place so their names, bounds and help agree.
#pragma once
#include <string>

#include "core/params.h"
#include "core/registry.h"

namespace vf {

// The tone settings both stipple styles read: the exponent c of their tone
// curve, the light level t above which no dot is drawn, and back-face
// culling for unfiltered swarms.
struct StippleTone {
  double power = 1.0, threshold = 1.0;
  bool cull = true;
  void read(Params& p, const BuildContext& c, double defaultPower, const std::string& powerHelp) {
    power = p.getDouble("power", defaultPower, powerHelp);
    threshold = p.getDouble("threshold", 1.0, "t: flies lit brighter than this get no dot");
    cull = p.getBool("cull_back_faces", true, "drop flies facing away from the eye (unfiltered swarms)");
    if (c.documenting) return;
    if (!(power > 0 && power <= 64)) p.fail("power", "'power' must be in (0, 64]");
    if (!(threshold >= 0 && threshold <= 1)) p.fail("threshold", "'threshold' must be in 0..1");
  }
};

}  // namespace vf
