// Each swarm's domain (particles/domain.h): its [swarm.region] and the
// [[clip]] planes that cut it, in the scene frame.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "core/limits.h"
#include "particles/domain.h"
#include "scene/scene.h"
#include "scene/scene_volumes.h"

namespace vf {

// Null for a swarm with neither region nor clip.
std::vector<std::shared_ptr<const FlyDomain>> swarmDomains(const Scene& scene, const SceneVolumes& volumes,
                                                           const ResourceLimits& limits);

// The window box `domain` lies in (FlyDomain::windowBounds on the frame's
// window), unset when there is no domain or the box is the whole window.
std::optional<WindowBox> swarmWindowBox(const FlyDomain* domain, const Volume& frame);

}  // namespace vf
