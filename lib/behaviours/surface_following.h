// The parameters every surface-following behaviour shares (DistributeFloaters,
// DistributeRandom): the iso-value, defaulting to the one that located the
// swarm, the reprojection damping and iterations (eq. 4.6), and where the
// kernels run. One reader so both behaviours document and check them alike.
#pragma once
#include <string>

#include "compute/opencl.h"
#include "core/error.h"
#include "behaviours/behaviour.h"
#include "behaviours/iso_param.h"
#include "volume/volume.h"

namespace vf {

struct SurfaceFollowing {
  IsoParam isoParam;
  std::string backendName, where;
  double iso = -1.0;
  double damping = 0.5;
  int reprojections = 1;
  Backend backend = Backend::Auto;

  // defaultReprojections: ControlPopulation, whose flies must stay on the
  // surface when no step follows its last round, iterates more.
  void read(Params& p, const BuildContext& c, int defaultReprojections = 1) {
    isoParam = IsoParam::read(p, "iso", "iso-value (default: the one that located the swarm)");
    damping = p.getDouble("damping", 0.5, "reprojection scale (eq. 4.6); 1 = full Newton step, which oscillates");
    reprojections = int(p.getInt("reprojections", defaultReprojections, "reprojection iterations per step"));
    backendName = p.getString("backend", "", "auto, opencl or reference (default: the command's --backend)");
    if (c.documenting) return;
    if (!(damping > 0 && damping <= 1)) p.fail("damping", "'damping' must be in (0, 1]");
    if (reprojections < 0 || reprojections > 20) p.fail("reprojections", "'reprojections' must be 0..20");
    if (!backendName.empty()) {
      try {
        backend = parseBackend(backendName);
      } catch (const Error& e) {
        p.fail("backend", e.what());
      }
    }
    where = p.site("");
  }

  void prepare(const Volume& v) {
    if (isoParam.given) iso = isoParam.resolve(v);
  }

  // The normalised iso-value to follow on this swarm.
  double isoFor(const Swarm& swarm) const {
    if (isoParam.given) return iso;
    if (swarm.isoNormalised < 0)
      badInput(where + ": no iso-value: give 'iso' (the swarm was not located by InitIsoBruteforce)");
    return swarm.isoNormalised;
  }

  // The OpenCL device to run on, or null for the C++ reference path.
  ComputeDevice* device(const RunContext& ctx) const {
    return acquireDevice(ctx.session, backendName.empty() ? ctx.backend : backend, ctx.device);
  }
};

}  // namespace vf
