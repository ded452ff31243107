// Visualisers turn a swarm into drawing primitives for one view (thesis
// chapter 5). Each is a plugin in lib/visualisers/<name>.cpp, registered by
// name with VF_REGISTER_VISUALISER and built from its [swarm.visualiser]
// table when the scene is parsed. A visualiser sees the swarm, its style, the
// view and this view's visibility labels; it never changes the swarm.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/registry.h"
#include "drawing/colour.h"
#include "drawing/drawing.h"
#include "swarm/swarm.h"
#include "view/view.h"
#include "visibility/cone_splat.h"

namespace vf {

class Volume;

// How a swarm is drawn: the settings of the thesis's Swarm pane (B.1) that
// belong to drawing. Filtering itself is the visibility stage's setting.
struct SwarmStyle {
  std::string name;
  Colour colour;
  int drawOrder = 0;
  bool depthTest = true;  // draw far to near so nearer marks cover farther ones
};

// What a visualiser gets for one swarm in one view.
struct SwarmInView {
  const Swarm& swarm;
  const SwarmStyle& style;
  const View& view;
  const Volume& volume;
  // This view's visibility labels (visibility/cone_splat.h), or null when the
  // swarm does not filter: then every fly may be drawn.
  const std::vector<uint8_t>* labels = nullptr;
  // The cone the swarm was filtered with (zero radius when it does not filter).
  ConeShape cone{};

  bool filtered() const { return labels != nullptr; }
  // The fly's surface layer: 1 = seen, k = behind k-1 surfaces, 0 = not
  // drawn (back-facing, off the page), kOccludedDeeper beyond the peeled
  // layers. Unfiltered swarms report 1 for every fly.
  uint8_t layer(size_t i) const { return labels ? (*labels)[i] : uint8_t(1); }
  bool visible(size_t i) const { return layer(i) == 1; }
};

class Visualiser {
 public:
  virtual ~Visualiser() = default;
  // Checks what depends on the volume, once it is loaded.
  virtual void prepare(const Volume&) {}
  virtual void draw(const SwarmInView& in, Layer& out) const = 0;
};

using VisualiserRegistry = Registry<Visualiser>;
VisualiserRegistry& visualiserRegistry();

inline std::unique_ptr<Visualiser> makeVisualiser(const std::string& type, Params& p, const BuildContext& c = {}) {
  return visualiserRegistry().make(type, p, c);
}

}  // namespace vf

// Registers Class (constructible from (Params&, const BuildContext&)).
#define VF_REGISTER_VISUALISER(Class, name, description)                                         \
  static const bool VF_CONCAT(vfRegistered_, __LINE__) = ::vf::visualiserRegistry().add(         \
      name, description, [](::vf::Params& p, const ::vf::BuildContext& c) {                      \
        return std::unique_ptr<::vf::Visualiser>(new Class(p, c));                               \
      })
