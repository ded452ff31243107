#include "scene/swarm_domains.h"

#include <cmath>

#include "volume/label_distance.h"

namespace vf {

std::vector<std::shared_ptr<const FlyDomain>> swarmDomains(const Scene& scene, const SceneVolumes& volumes,
                                                           const ResourceLimits& limits) {
  std::vector<std::shared_ptr<const FlyDomain>> out(scene.swarms.size());
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const SwarmSpec& spec = scene.swarms[i];
    auto d = std::make_shared<FlyDomain>(volumes.frame());
    const RegionSpec& r = spec.region;
    switch (r.kind) {
      case RegionSpec::Kind::None: break;
      case RegionSpec::Kind::Box: d->add(boxPart(r.lo, r.hi, r.marginMm, r.inside)); break;
      case RegionSpec::Kind::Sphere: d->add(spherePart(r.centre, r.radiusMm, r.marginMm, r.inside)); break;
      case RegionSpec::Kind::Labels: {
        const SceneVolume& v = volumes.entries.at(size_t(r.volumeIndex));
        const std::string where = r.location + ": swarm \"" + spec.style.name + "\" region";
        // A derived volume's region is the labels it selects, on their own grid.
        const std::vector<int64_t> values = v.selected.empty() ? resolveLabels(*v.labels, r.labels, where) : v.selected;
        auto dist = std::make_shared<LabelDistance>(v.labels->data, values, r.marginMm, limits, where);
        d->add(labelPart(std::move(dist), r.marginMm, r.inside));
        break;
      }
    }
    for (const ClipSpec& c : scene.clips)
      if (c.applies(spec.style.name)) d->add(clipPart(c.point, c.normals));
    if (!d->empty()) out[i] = std::move(d);
  }
  return out;
}

std::optional<WindowBox> swarmWindowBox(const FlyDomain* domain, const Volume& frame) {
  if (!domain) return std::nullopt;
  const WindowBox box = domain->windowBounds(frame.windowExtent());
  if (box.contains(WindowBox{Vec3d(0.0), frame.windowExtent()})) return std::nullopt;
  return box;
}

}  // namespace vf
