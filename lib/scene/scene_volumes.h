// A scene's volumes, loaded: every [[volume]] in the frame of the first
// (volume/resample.h), label maps with their names and colours, and the
// volumes derived from them (a blurred indicator of chosen labels, whose
// iso 0.5 is a smooth surface every behaviour works on unchanged).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/session.h"
#include "scene/scene.h"
#include "volume/label_table.h"
#include "volume/volume.h"

namespace vf {

// A kind = "labels" volume as read: its own grid, raw label values.
struct LabelMap {
  VoxelData data;
  LabelTable table;
  std::string name;  // the scene's name for it
};

struct SceneVolume {
  std::string name;
  Volume volume;                            // in the scene frame
  std::shared_ptr<const LabelMap> labels;   // label maps, and the map a derived volume comes from
  std::vector<int64_t> selected;            // derived: the label values it selects
};

class SceneVolumes {
 public:
  std::vector<SceneVolume> entries;

  const Volume& frame() const { return entries.front().volume; }
  const Volume& operator[](size_t i) const { return entries.at(i).volume; }
  const Volume& of(const SwarmSpec& s) const { return entries.at(size_t(s.volumeIndex)).volume; }
  size_t size() const { return entries.size(); }
};

// Loads, checks and derives every volume in scene order. Each volume after
// the first is loaded under what the earlier ones left of --max-memory, and
// refused when it does not overlap the first.
SceneVolumes loadSceneVolumes(Session& session, const Scene& scene, int threads = 0);

// The label values `wanted` (values or names as written) name in `map`;
// BadInput naming `where` and listing the known names for an unknown one.
std::vector<int64_t> resolveLabels(const LabelMap& map, const std::vector<std::string>& wanted,
                                   const std::string& where);

// `colour = "label"` swarms take the colour of the label they show (the
// first selected label of their derived volume or region).
void applyLabelColours(Scene& scene, const SceneVolumes& volumes);

}  // namespace vf
