// Visualisers turn a swarm into drawing primitives for one view (thesis
// chapter 5). Each is a plugin in lib/styles/<name>.cpp, registered by
// name with VF_REGISTER_VISUALISER and built from its [swarm.visualiser]
// table when the scene is parsed. A visualiser sees the swarm, its style, the
// view and this view's visibility labels; it never changes the swarm.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "core/registry.h"
#include "core/colour.h"
#include "styles/drawing.h"
#include "particles/swarm.h"
#include "view/view.h"
#include "view/cone_splat.h"

namespace vf {

class FlyDomain;

class Session;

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
  Session& session;  // shared resources (blur caches) and limits
  const Swarm& swarm;
  const SwarmStyle& style;
  const View& view;
  const Volume& volume;
  // This view's visibility labels (view/cone_splat.h), or null when the
  // swarm does not filter: then every fly may be drawn.
  const std::vector<uint8_t>* labels = nullptr;
  // The cone the swarm was filtered with (zero radius when it does not filter).
  ConeShape cone{};
  // The swarm's particle spacing σ′ (median nearest-neighbour distance),
  // window units; 0 for fewer than two flies.
  double spacing = 0.0;
  // Where the swarm lives (its region and clips); null: everywhere. Line
  // styles stop their traces where it ends.
  const FlyDomain* domain = nullptr;
  // The nearest cone depth per pixel of the ID buffer this swarm was
  // filtered in (first pass), when its visualiser asked for it
  // (Visualiser::testsPointsInView); null otherwise.
  const IdBuffer* depths = nullptr;
  // The other surfaces that hide this swarm in this view: the filtering
  // swarms of its visibility group with an iso-value, each on its volume and
  // within its domain (what the near-field check walks through for flies).
  struct Occluder {
    const Volume* volume = nullptr;
    double iso = 0.0;  // normalised
    const FlyDomain* domain = nullptr;
  };
  std::vector<Occluder> occluders{};

  // σ′ on the page, in points at the camera target's depth.
  double pageSpacing() const { return spacing * view.camera.scale(); }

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
  // Appends this swarm's marks in this view to `out`, each with its depth;
  // composition (output/compose.h) decides the paint order.
  virtual void draw(const SwarmInView& in, MarkList& out) const = 0;
  // The per-fly fields it reads, checked against the script when the scene
  // is read (Behaviour::needs).
  virtual std::vector<FieldNeed> needs() const { return {}; }
  // True when draw() tests points of its own (not flies) against the view's
  // ID buffer: the visibility stage then keeps its depths (SwarmInView::depths).
  virtual bool testsPointsInView() const { return false; }
  // Its marks trace outlines, whose length grows with the square root of
  // the flies seen, not with their number (scene/empty_drawing.h).
  virtual bool drawsOutlines() const { return false; }
  // False for a visualiser that draws nothing by design (Hide).
  virtual bool drawsMarks() const { return true; }
  // What to change when it draws (next to) nothing: the likely cause and the
  // parameter, for the warning of scene/empty_drawing.h.
  virtual std::string fewMarksHint() const { return "check its parameters (volumeflies list)"; }
};

// A fly a visualiser may draw in this view, projected.
struct ShownFly {
  size_t index;
  Vec3d position, normal;  // window units; unit normal
  double x, y, depth;      // camera page coordinates (points) and depth
};

// Calls f(const ShownFly&) in fly order for every fly the view shows among
// flies [begin, end): when the swarm filters, the flies the visibility stage
// saw; otherwise those facing the eye (n·e > 0, thesis 5.1) unless
// cullBackFaces is false. Flies behind the eye or more than `margin` points
// off the printable box are skipped.
template <class F>
void forEachShownFly(const SwarmInView& in, bool cullBackFaces, double margin, size_t begin, size_t end, F&& f) {
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  for (size_t i = begin; i < end; ++i) {
    const Vec3d p(s.position[i]), n(s.normal[i]);
    if (in.filtered()) {
      if (!in.visible(i)) continue;
    } else if (cullBackFaces && n.dot(cam.toEye(p)) <= 0.0) {
      continue;
    }
    const auto q = cam.project(p);
    if (!q.inFront || q.x < -margin || q.y < -margin || q.x > cam.pageWidth() + margin ||
        q.y > cam.pageHeight() + margin)
      continue;
    f(ShownFly{i, p, n, q.x, q.y, q.depth});
  }
}

// The same over every fly.
template <class F>
void forEachShownFly(const SwarmInView& in, bool cullBackFaces, double margin, F&& f) {
  forEachShownFly(in, cullBackFaces, margin, 0, in.swarm.size(), f);
}

// forEachShownFly for visualisers whose marks depend on one fly each:
// f(const ShownFly&, MarkList&) runs on all cores over chunks of the flies,
// each adding to its chunk's list, and the lists are appended to `out` in
// fly order, so the marks are those of one serial pass, for any thread
// count. f must only read shared state. In one thread a million flies'
// dots took 0.03 s of a 0.19 s view.
template <class F>
void drawShownFlies(const SwarmInView& in, bool cullBackFaces, double margin, MarkList& out, F&& f) {
  const size_t n = in.swarm.size();
  constexpr size_t kFliesPerChunk = 16384;
  const int threads = resolveThreads(0);
  const size_t chunks = std::max<size_t>(1, std::min(size_t(threads) * 4, n / kFliesPerChunk));
  std::vector<MarkList> parts(chunks);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    forEachShownFly(in, cullBackFaces, margin, b, e, [&](const ShownFly& fly) { f(fly, parts[c]); });
  });
  for (const MarkList& part : parts) out.append(part);
}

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
