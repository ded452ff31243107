#include "scene/clip_drawing.h"

#include <cmath>
#include <functional>

#include "core/parallel.h"
#include "particles/domain.h"
#include "styles/clip_outline.h"
#include "styles/section_lining.h"
#include "volume/volume.h"

namespace vf {
namespace {

constexpr double kPointsPerMm = 72.0 / 25.4;

// A cut is hidden by what hides the swarm's flies: the surfaces of the
// filtering swarms of its group (its own outside the cut included) that are
// drawn with a depth test. A swarm that does not filter is never hidden,
// nor is its cut. Swarms without an iso-value have no surface to walk.
std::vector<CutOccluder> occludersOf(const Scene& scene, size_t i, const SceneVolumes& volumes) {
  std::vector<CutOccluder> out;
  const SwarmSpec& spec = scene.swarms[i];
  if (!spec.filter.enabled) return out;
  for (size_t j = 0; j < scene.swarms.size(); ++j) {
    const SwarmSpec& o = scene.swarms[j];
    if (!o.filter.enabled || o.filter.group != spec.filter.group || o.swarm.isoNormalised < 0) continue;
    if (j != i && !o.style.depthTest) continue;
    out.push_back({&volumes.of(o), o.swarm.isoNormalised, o.domain.get()});
  }
  return out;
}

}  // namespace

void drawClipCuts(Session& session, const Scene& scene, size_t i, const SceneVolumes& volumes, const View& view,
                  MarkList& out) {
  const SwarmSpec& spec = scene.swarms[i];
  if (spec.swarm.isoNormalised < 0) return;
  const Volume& volume = volumes.of(spec);
  const double iso = spec.swarm.isoNormalised;
  // Window to patient is affine; a plane's normal goes back through its transpose.
  const Vec3d origin = volume.windowToPatient(Vec3d(0.0));
  openvdb::math::Mat3d a;
  for (int c = 0; c < 3; ++c) {
    Vec3d e(0.0);
    e[c] = 1.0;
    const Vec3d col = volume.windowToPatient(e) - origin;
    for (int r = 0; r < 3; ++r) a[r][c] = col[r];
  }
  const double voxel = volume.meanVoxelInWindow();
  const double nudge = 0.25 * voxel;
  const Vec3d ext = volume.windowExtent();
  auto inBox = [&](const Vec3d& p) {
    for (int k = 0; k < 3; ++k)
      if (p[k] < 0.0 || p[k] > ext[k]) return false;
    return true;
  };
  CutSight sight{occludersOf(scene, i, volumes), &session, resolveThreads(0)};
  for (const ClipSpec& c : scene.clips) {
    if ((!c.outline && c.fill == ClipSpec::Fill::None) || !c.applies(spec.style.name)) continue;
    const float width = float(c.outlineWidthMm * kPointsPerMm);
    std::vector<std::vector<Vec3d>> pieces, lining;
    for (size_t k = 0; k < c.normals.size(); ++k) {
      Vec3d nw = a.transpose() * c.normals[k];
      nw.normalize();
      const CutPlane plane{volume.patientToWindow(c.point), nw};
      if (!cutFaceSeen(plane, view.camera)) continue;
      // The plane's cut face: where the wedge's other planes remove, and
      // where the rest of the swarm's domain holds.
      auto keep = [&](const Vec3d& w) {
        const Vec3d p = volume.windowToPatient(w);
        for (size_t j = 0; j < c.normals.size(); ++j)
          if (j != k && c.normals[j].dot(p - c.point) <= 0.0) return false;
        return !spec.domain || spec.domain->contains(w - nw * nudge);
      };
      if (c.outline)
        for (auto& l : cutOutline(volume, iso, plane, keep)) pieces.push_back(std::move(l));
      if (c.fill != ClipSpec::Fill::Hatch) continue;
      // The section: inside the swarm's material, less the material of a
      // denser swarm on the same volume this clip also lines (the bone
      // inside the skin), which is lined in its own colour.
      auto inFace = [&](const Vec3d& w) {
        if (!inBox(w)) return false;
        const double f = volume.value(w);
        if (f < iso || !keep(w)) return false;
        for (size_t j = 0; j < scene.swarms.size(); ++j) {
          const SwarmSpec& o = scene.swarms[j];
          if (j == i || o.volumeIndex != spec.volumeIndex || !(o.swarm.isoNormalised > iso) ||
              f < o.swarm.isoNormalised || !c.applies(o.style.name))
            continue;
          if (!o.domain || o.domain->contains(w - nw * nudge)) return false;
        }
        return true;
      };
      LiningSettings ls;
      ls.spacing = c.fillSpacingMm * kPointsPerMm;
      ls.angleDeg = c.fillAngleDeg;
      for (auto& l : sectionLines(volume, plane, inFace, view.camera, ls, sight.threads)) lining.push_back(std::move(l));
    }
    if (!lining.empty()) drawCutLines(lining, sight, view, spec.style.colour, width, true, out);
    if (!pieces.empty()) drawCutLines(joinCutPieces(std::move(pieces), 0.5 * voxel), sight, view, spec.style.colour, width, false, out);
  }
}

}  // namespace vf
