#include "styles/hatch_base.h"

#include <algorithm>

#include "core/parallel.h"
#include "styles/even_spacing.h"
#include "styles/hatch_strokes.h"
#include "styles/stipple_shading.h"
#include "volume/volume.h"

namespace vf {

HatchBase::HatchBase(Params& p, const BuildContext& c) {
  const std::string dir = p.getTextOrNumbers("direction", "field", 3, worldDirection_, "\"field\" or [x, y, z]",
                                             "\"field\": the smoothed cross-field d1/d2 (needs SmoothField); or a preferred direction in patient axes (x left, y posterior, z superior)");
  cross_ = p.getBool("cross", false, "cross-hatching: the second direction too (d2, or n x d)");
  settings_.segments = int(p.getInt("segments", 10, 1, 1000, "segments per hatch (Table 6.2: 10)"));
  settings_.length = p.getDouble("length", 0.005, "segment length in window units (Table 6.2: 0.005)");
  width_ = MarkSize::read(p, "width", "0.25 pt", "line width: points, \"N mm\", \"N pt\" or \"N spacing\"");
  settings_.reproject = p.getBool("reproject", true, "pull every traced point back onto the iso-surface (one Newton step)");
  settings_.fieldRadius = p.getDouble("field_radius", 0.0, "flies averaged into the field and linked to segments within this, window units; 0 = 1.5 particle spacings");
  cull_ = p.getBool("cull_back_faces", true, "drop flies facing away from the eye (unfiltered swarms)");
  const std::string fallback = p.getTextOrNumbers(
      "fallback", "none", 3, fallbackDirection_, "\"none\", \"view_up\" or [x, y, z]",
      "direction = \"field\": where the field's reliability rho is low (flat faces, spheres) blend towards this "
      "direction projected onto the surface: a vector in patient axes, or the view's up; \"none\" = the thesis");
  settings_.fallback.rhoFull = p.getDouble("fallback_rho", 0.25, "with a fallback: the mean rho at and above which the field is used alone; below it the hatches blend linearly towards the fallback, reaching it at rho = 0");
  settings_.maxTurnDegrees = p.getDouble("max_turn", kDefaultMaxTurnDegrees, "a hatch stops where the surface normal has turned by more than this many degrees from its fly's (no fringe over an edge); 0 = no limit");
  spacing_ = p.getDouble("spacing", 0.0, "evenly spaced hatches: drop hatches whose fly is closer than this (window units) to a drawn one, cut them within half of it; 0 = every hatch");
  if (c.documenting) return;
  if (!(spacing_ >= 0 && spacing_ < 1)) p.fail("spacing", "'spacing' must be in [0, 1) window units");
  if (dir.empty()) {
    const Vec3d v(worldDirection_[0], worldDirection_[1], worldDirection_[2]);
    if (!(v.length() > 1e-9) || !std::isfinite(v.length())) p.fail("direction", "'direction' must be a non-zero vector");
  } else if (dir != "field") {
    p.fail("direction", "'direction' must be \"field\" or [x, y, z], got \"" + dir + "\"");
  }
  settings_.useField = dir == "field";
  if (fallbackDirection_.size() == 3) {
    const Vec3d v(fallbackDirection_[0], fallbackDirection_[1], fallbackDirection_[2]);
    if (!(v.length() > 1e-9) || !std::isfinite(v.length())) p.fail("fallback", "'fallback' must be a non-zero vector");
    settings_.fallback.kind = HatchSettings::Fallback::Kind::Vector;
  } else if (fallback == "view_up") {
    settings_.fallback.kind = HatchSettings::Fallback::Kind::ViewUp;
  } else if (fallback != "none") {
    p.fail("fallback", "'fallback' must be \"none\", \"view_up\" or [x, y, z], got \"" + fallback + "\"");
  }
  if (settings_.fallback.kind != HatchSettings::Fallback::Kind::None && !settings_.useField)
    p.fail("fallback", "'fallback' only applies to direction = \"field\" (a preferred direction is its own fallback)");
  if (!(settings_.fallback.rhoFull > 0 && settings_.fallback.rhoFull <= 1)) p.fail("fallback_rho", "'fallback_rho' must be in (0, 1]");
  if (!(settings_.maxTurnDegrees >= 0 && settings_.maxTurnDegrees <= 180)) p.fail("max_turn", "'max_turn' must be in 0..180 degrees");
  if (settings_.segments < 1 || settings_.segments > 1000) p.fail("segments", "'segments' must be 1..1000");
  if (!(settings_.length > 0 && settings_.length < 1)) p.fail("length", "'length' must be in (0, 1) window units");
  if (settings_.fieldRadius < 0 || settings_.fieldRadius >= 1) p.fail("field_radius", "'field_radius' must be in [0, 1)");
}

void HatchBase::draw(const SwarmInView& in, MarkList& out) const {
  const Swarm& s = in.swarm;
  if (s.size() == 0) return;
  if (s.isoNormalised < 0)
    badInput("swarm \"" + s.name + "\": hatching needs flies on an iso-surface (located by InitIsoBruteforce or FindIsoHillclimber)");
  HatchSettings hs = settings_;
  if (!hs.useField) {
    // Patient axes into window axes, as the camera's angles.
    Vec3d v(worldDirection_[0], worldDirection_[1], worldDirection_[2]);
    v = in.volume.patientRotation().transpose() * v;
    hs.preferred = v / v.length();
  }
  if (hs.fallback.kind == HatchSettings::Fallback::Kind::Vector) {
    // The second axis is the patient axis least aligned with the first,
    // so an axis-aligned block gets hatches along its edges on every face.
    const Vec3d f(fallbackDirection_[0], fallbackDirection_[1], fallbackDirection_[2]);
    const Vec3d af(std::abs(f[0]), std::abs(f[1]), std::abs(f[2]));
    const Vec3d g = af[0] <= af[1] && af[0] <= af[2] ? Vec3d(1, 0, 0) : af[1] <= af[2] ? Vec3d(0, 1, 0) : Vec3d(0, 0, 1);
    const openvdb::math::Mat3d toWindow = in.volume.patientRotation().transpose();
    const Vec3d fw = toWindow * (f / f.length());
    Vec3d gw = toWindow * g;
    gw = gw - fw * fw.dot(gw);
    hs.fallback.vector = fw;
    hs.fallback.second = gw / gw.length();
  }
  hs.camera = &in.view.camera;
  const int threads = resolveThreads(0);
  hs.domain = in.domain;
  const HatchTracer tracer(s, in.volume, s.isoNormalised, hs, in.spacing, threads);
  const Camera& cam = in.view.camera;
  const float width = float(width_.points(in));
  const Colour paper = in.view.page.background.a > 0 ? in.view.page.background : Colour{1, 1, 1, 1};

  struct Job { size_t fly; int count; double light; };
  std::vector<Job> jobs;
  forEachShownFly(in, cull_, 0.0, [&](const ShownFly& f) {
    const double l = in.view.light.diffuse(f.normal, f.position, cam);
    const int n = hatchesFor(in, f.index, l);
    if (n > 0) jobs.push_back({f.index, n, l});
  });
  // Traced in parallel into per-job slots, then drawn in job order: the
  // marks do not depend on the thread count.
  std::vector<std::array<HatchTracer::Hatch, 2>> traced(jobs.size());
  parallelFor(jobs.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k)
      for (int h = 0; h < jobs[k].count; ++h) traced[k][size_t(h)] = tracer.trace(jobs[k].fly, h == 1);
  });
  if (spacing_ > 0) {
    // In the flies' random order, so which hatch survives does not depend
    // on where the scan starts; one family per direction.
    std::vector<size_t> order(jobs.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      const float ra = s.random[jobs[a].fly], rb = s.random[jobs[b].fly];
      return ra != rb ? ra < rb : jobs[a].fly < jobs[b].fly;
    });
    EvenSpacing family[2] = {EvenSpacing(spacing_), EvenSpacing(spacing_)};
    for (size_t k : order)
      for (int h = 0; h < jobs[k].count; ++h) family[h].accept(traced[k][size_t(h)]);
  }
  auto shown = [&](int32_t fly) {
    if (fly < 0) return false;
    if (in.filtered()) return in.visible(size_t(fly));
    if (!cull_) return true;
    const Vec3d p(s.position[size_t(fly)]);
    return Vec3d(s.normal[size_t(fly)]).dot(cam.toEye(p)) > 0.0;
  };
  std::vector<PagePoint> line;
  for (size_t k = 0; k < jobs.size(); ++k) {
    const Colour ink = inkTone(in.style.colour, paper, jobs[k].light);
    for (int h = 0; h < jobs[k].count; ++h) drawShownSegments(traced[k][size_t(h)], cam, shown, width, ink, out, line, uint32_t(jobs[k].fly));
  }
}

}  // namespace vf
