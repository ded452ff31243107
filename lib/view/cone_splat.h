// Cone splatting (thesis 5.1, eqs 5.1–5.4): hidden-surface removal for
// particles without building a surface. Back-facing particles (n·e ≤ 0) are
// dropped; every other particle is drawn as a fan of k triangles, a cone with
// its apex at the particle and its base pushed l away from the eye, scaled so
// its outline matches the particle's oriented disc of radius r (semi-axes r
// and r·(n·e)). The cones of all sets go into one ID buffer with a depth test
// (per pixel the nearest cone wins, ties to the smaller id); every id left in
// the buffer is visible. Peeling repeats this without the particles already
// labelled, so pass k finds the k-th surface. Rasterisation samples pixel
// centres and interpolates depth linearly in screen space (exact for an
// orthographic camera, and cones are a few pixels wide under perspective);
// each cone also claims the pixel holding its apex, so cones smaller than a
// pixel are still seen. Threads own row bands of the buffer, and a per-pixel
// minimum does not depend on drawing order, so results are bit-identical for
// any thread count.
//
// Cost per pass: O(N) to cull and bin, O(N·k) triangle set-up plus O(covered
// pixels) for the front-facing particles not yet labelled, and O(pixels) to
// clear and scan the buffer. Memory: 8 bytes per buffer pixel and about 6
// per particle. About 0.1 s for a million particles at 1024² on one core.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "core/huge_pages.h"
#include "view/camera.h"

namespace vf {

struct ConeShape {
  double radius = 0.0;  // disc radius r in window units (> 0)
  double length = 0.0;  // cone length l in window units (≥ 0), base pushed away from the eye
  int triangles = 8;    // fan triangle count k (3..64)
  // Depth slack in window units (≥ 0): a particle whose apex lies at most
  // this far behind the nearest cone at its own apex pixel counts as visible
  // even when another id holds the pixel. 0 is the thesis's pure ID scan.
  // Where a surface turns away near a silhouette, many particles of the
  // same surface project into one pixel and all but one would be lost; a
  // slack below the gap between surfaces keeps them without letting a
  // surface behind show through.
  double slack = 0.0;
};

// One set of particles taking part in the shared ID buffer (one swarm).
struct SplatSet {
  const std::vector<Vec3f>* position = nullptr;  // window coordinates
  const std::vector<Vec3f>* normal = nullptr;    // unit normals
  ConeShape cone;
};

// Labels per particle. 1..254: the particle lies on the k-th surface layer
// seen from the eye (1 = visible).
constexpr uint8_t kNotDrawn = 0;  // back-facing (n·e ≤ 0), apex off the buffer, or behind an orthographic eye
constexpr uint8_t kOccludedDeeper = 255;  // front-facing but under more surfaces than the passes peeled

// The memory of an ID buffer, kept by a caller that splats view after view
// (a turntable, the preview) so a 4096² buffer is not faulted in afresh each
// time. One splat at a time uses one scratch.
class SplatScratch {
 public:
  // At least n entries, contents undefined.
  uint64_t* reserve(size_t n) {
    if (n > capacity_) {
      data_.reset();
      data_.reset(new uint64_t[n]);
      adviseHugePages(data_.get(), n * sizeof(uint64_t));
      capacity_ = n;
    }
    return data_.get();
  }
  const uint64_t* data() const { return data_.get(); }
  size_t bytes() const { return capacity_ * sizeof(uint64_t); }

 private:
  std::unique_ptr<uint64_t[]> data_;
  size_t capacity_ = 0;
};

struct IdBuffer;

struct SplatOptions {
  int width = 1024, height = 1024;  // ID buffer pixels covering the camera's page (pageWidth × pageHeight points)
  int layers = 1;                   // peeling passes (1..254)
  int threads = 1;                  // 0 = all cores
  SplatScratch* scratch = nullptr;  // null: a buffer of the call's own
  // When set, receives the first pass's nearest depths (IdBuffer::depth
  // only; `id` left empty): line styles test their own points against it.
  IdBuffer* firstPass = nullptr;
};

// One label vector per set (same sizes as the sets). Throws BadInput for a
// bad buffer size, layer count or cone, mismatched positions and normals, or
// a perspective eye inside the data.
std::vector<std::vector<uint8_t>> splatVisibility(const std::vector<SplatSet>& sets, const Camera& cam,
                                                  const SplatOptions& opt);

// The candidates before any cone is drawn: 1 for every fly splatVisibility
// would draw (front-facing, in front of the eye, apex on the buffer),
// kNotDrawn for the others; opt.layers is ignored. Same errors as
// splatVisibility. For a group whose walk decides (visibility.h, conesDecide).
std::vector<std::vector<uint8_t>> facingFlies(const std::vector<SplatSet>& sets, const Camera& cam,
                                              const SplatOptions& opt);

// The k base points c(θ_j), θ_j = 2πj/k, of eq. 5.4 for one particle in
// window coordinates (the apex is p itself); e is the unit to-eye vector.
// For a visualiser that draws the cones.
void coneBase(const Vec3d& p, const Vec3d& n, const Vec3d& e, const ConeShape& c, std::vector<Vec3d>& out);

// The ID buffer of one pass, row-major from the page's top-left: id = set
// offset + index (global, in set order), ~0u and +inf depth where empty;
// depth along the camera's view direction.
struct IdBuffer {
  int width = 0, height = 0;
  std::vector<uint32_t> id;
  std::vector<float> depth;
};
constexpr uint32_t kNoId = ~0u;

// One pass over the particles with include[s][i] != 0 (null = all); back-facing
// and off-buffer particles are skipped either way. opt.layers is ignored.
IdBuffer rasteriseCones(const std::vector<SplatSet>& sets, const std::vector<std::vector<uint8_t>>* include,
                        const Camera& cam, const SplatOptions& opt);

}  // namespace vf
