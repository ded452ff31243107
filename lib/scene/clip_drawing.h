// What a [[clip]] draws on each swarm it cuts: the outline of the cut (one
// stroke per closed curve, across the planes of a wedge) and, with
// fill = "hatch", its section lining; both hidden where nearer surfaces of
// filtering, depth-tested swarms of the swarm's filter group lie in the way.
#pragma once
#include <cstddef>

#include "scene/scene.h"
#include "scene/scene_volumes.h"
#include "styles/drawing.h"
#include "view/view.h"

namespace vf {

class Session;

void drawClipCuts(Session& session, const Scene& scene, size_t swarm, const SceneVolumes& volumes, const View& view,
                  MarkList& out);

}  // namespace vf
