// The visibility stage (thesis 5.1, A.1.1 "Swarm filtering"): for one view,
// which flies of the filtering swarms are seen. All swarms with filtering on
// are splatted as cones into one shared ID buffer (lib/view/cone_splat.h)
// so they occlude each other; a swarm with filtering off neither is hidden
// nor hides (the thesis's transparent surfaces, figure 5.11). The result is a
// label per fly per view: 1 on the first surface seen from the eye, k on the
// k-th when peeling is asked for, kOccludedDeeper beyond, kNotDrawn for back
// faces and flies off the page.
//
// Cost: one spacing estimate per swarm (a few thousand nearest-neighbour
// queries), then per peeling pass k triangles per front-facing fly
// rasterised on all cores.
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "particles/swarm_stats.h"
#include "particles/swarm.h"
#include "view/view.h"
#include "view/cone_splat.h"

namespace vf {

class FlyDomain;

class Session;
class Volume;

// Per swarm, from its [swarm.visibility] table. Radius and length are in
// units of the swarm's particle spacing, so one setting suits any Δx.
struct FilterSettings {
  bool enabled = false;
  double radius = 0.0;  // 0 = kDefaultConeRadius
  double length = 0.0;  // 0 = kDefaultConeLength
  double slack = -1.0;  // depth slack in spacings; negative = kDefaultDepthSlack
  int triangles = 8;
  int layers = 1;  // peeling passes; >1 labels the 2nd, 3rd... surfaces
  // The near-field check, in voxels (negative = kDefaultNearFieldVoxels,
  // infinity = the whole line of sight, 0 = none: the thesis's pure cone
  // splatting); see nearFieldLength.
  double nearField = -1.0;
  // Whether the cones are splatted. Auto: only where they decide something
  // the line-of-sight walk does not (conesDecide); Always: as pre-selection
  // of the walk's candidates too, as before issue 35.
  enum class Cones { Auto, Always };
  Cones cones = Cones::Auto;
  // Filtering swarms of one group share an ID buffer and hide each other;
  // swarms of different groups do not. "" is the scene's common group.
  std::string group;
  // Keep the group's first-pass depths (ViewVisibility::depths) for this
  // swarm: its visualiser tests points that are not flies (contours).
  bool keepDepths = false;
};
// Defaults chosen by the sweep in docs/visibility.md (best F1 against the
// Embree ray-cast truth on bonsai and LIDC2, precision and recall above the
// issue's 0.97 and 0.95 at every view). Without the near-field check the
// best cones were radius 1.25, length 4, slack 0.
constexpr double kDefaultConeRadius = 0.75;
constexpr double kDefaultConeLength = 8.0;
constexpr double kDefaultDepthSlack = 16.0;
// The walk runs to where the line of sight leaves the data: cones cannot
// hide a fly behind a sheet the Δx lattice barely sampled, however far it
// lies (bonsai seen from below its pot: precision 0.77 with a 24-voxel walk).
constexpr double kDefaultNearFieldVoxels = std::numeric_limits<double>::infinity();

// The near-field check: every fly the cones call visible is also walked
// towards the eye through the trilinear field of the group's iso-values
// (lib/view/trilinear_ray.h, the walk the truth's near field uses),
// and hidden if a surface lies in the way within this length (window units):
// `nearField` voxels, and at least (slack + length) spacings, so the
// occluder that a slack admits a fly behind always lies within it. Cones
// cannot hide a fly behind a surface that has too few flies of its own to
// splat (thin sheets with flies on one side, rims, specks the Δx lattice
// never sampled). By default the walk is unbounded and the cones only pick
// the candidates; the volume's CellRanges keep the long walk cheap.
double nearFieldLength(const FilterSettings& f, double spacing, double voxel);

// Per scene, from [visibility]: the ID buffer all filtering swarms share.
// The automatic size is oversample × the PNG's pixels, raised where needed
// so that neighbouring flies of the densest filtering swarm lie at least
// kMinPixelsPerSpacing apart on the buffer (a pixel names one fly: below
// that, flies near silhouettes crowd each other out), up to kMaxAutoBuffer.
struct BufferSettings {
  int resolution = 0;       // pixels along the page's longer side; 0 = automatic
  double oversample = 1.0;
};
constexpr double kMinPixelsPerSpacing = 3.0;
constexpr int kMaxAutoBuffer = 4096;


// The cone a filtering swarm is splatted with (window units).
ConeShape coneFor(const FilterSettings& f, double spacing);

struct ViewVisibility {
  // One per swarm passed in; empty for swarms that do not filter.
  std::vector<std::vector<uint8_t>> labels;
  std::vector<ConeShape> cones;  // zero radius for swarms that do not filter
  std::vector<double> spacings;  // particleSpacing of each filtering swarm, else 0
  // Per swarm that asked (FilterSettings::keepDepths): the nearest cone
  // depth per ID-buffer pixel of its group's first pass; else null.
  std::vector<std::shared_ptr<const IdBuffer>> depths;
  int width = 0, height = 0;     // ID buffer pixels
  double seconds = 0.0;          // the whole stage
  double prepareSeconds = 0.0;   // of it, spacings and facing normals
  double splatSeconds = 0.0;     // the cone splatting
  double nearSeconds = 0.0;      // the near-field check
};

// The ID-buffer size (width, height in pixels) for a view whose densest
// filtering swarm has flies `spacing` apart (window units; 0 = unknown).
std::array<int, 2> bufferSize(const BufferSettings& b, const View& view, double spacing);

// Given the volume, the back-face test and the cones' orientation use each
// fly's facing normal (facingNormals) instead of its stored shading normal,
// and the near-field check runs (on swarms that have an iso-value); without
// it (synthetic tests), the stored normals and cones alone. A fly the check
// hides is labelled as under one surface (2) when peeling, else
// kOccludedDeeper.
// What the facing normals and the near-field walk read: one volume for
// every swarm, or each swarm its own (scenes with several volumes) with the
// domain it lives in (particles/domain.h).
struct SwarmSurfaces {
  SwarmSurfaces(const Volume* all = nullptr, Session* session = nullptr)  // NOLINT: one volume converts
      : all(all), session(session) {}
  const Volume* all = nullptr;
  // Keeps each volume's CellRanges for the walk across views; without it,
  // every view makes its own.
  Session* session = nullptr;
  std::vector<const Volume*> perSwarm;     // overrides `all` when not empty
  std::vector<const FlyDomain*> domains;   // per swarm; null or absent = everywhere
  const Volume* of(size_t i) const { return perSwarm.empty() ? all : perSwarm[i]; }
  const FlyDomain* domain(size_t i) const { return i < domains.size() ? domains[i] : nullptr; }
};

// Whether a group's cones can change any answer of its walk: with the walk
// running the whole line of sight of every fly through the iso-surfaces of
// every filtering swarm of the group, the cones would only pre-select the
// flies it walks, and every fly they leave out that the walk would show is
// one they hid wrongly (against the ray-cast truth recall rises, precision
// stays; docs/visibility.md). They still decide for peeling (layers > 1),
// for line styles that test against their depths (keepDepths), for a
// bounded walk, for a swarm with no iso-value or no volume to walk, and
// where a swarm asks for them (Cones::Always). Filters of swarms that do
// not filter are ignored.
bool conesDecide(const std::vector<const Swarm*>& swarms, const std::vector<FilterSettings>& filters,
                 const SwarmSurfaces& surfaces);

ViewVisibility computeVisibility(const std::vector<const Swarm*>& swarms, const std::vector<FilterSettings>& filters,
                                 const View& view, const BufferSettings& buffer, int threads,
                                 const SwarmSurfaces& surfaces = {});

// The normal a fly's surface has right where it lies: the gradient of the
// interpolated field over ±kFacingHalfStep voxels, −g/|g| like the stored
// normal. The stored normal (central differences over ±1 voxel)
// shades smoothly but is a voxel-wide average: near silhouettes it can face
// the eye where the surface itself has already turned away, and such flies
// were the largest class of false "visible" calls against the ray-cast truth
// (docs/visibility.md).
constexpr double kFacingHalfStep = 0.25;
std::vector<Vec3f> facingNormals(const Swarm& swarm, const Volume& volume, int threads);

}  // namespace vf
