// Ground truth for contour drawings (thesis 5.3.4, silhouettes): where does
// the meshed iso-surface have a visible occluding contour in a view, and
// how well do a visualiser's strokes follow it? `volumeflies check-contours`
// runs this per contour swarm and view (docs/contours.md).
//
// Everything lives on one raster laid over the camera's page (the printable
// box) from its corner: N pixels along the longer side, square pixels.
//
// 1. The truth: one Embree primary ray per pixel centre against the swarm's
//    own iso-surface (IsoSurfaceTruth::primaryHits), hits outside the
//    swarm's domain skipped. Between 4-neighbours a contour pixel is
//      - the hit side of a hit | miss pair (the outline against the
//        background), and
//      - the nearer of two hits whose depths differ by more than a
//        continuous surface could give: an occluding fold in front of
//        what lies behind it.
//    The depth-jump threshold is the depth a surface seen at the grazing
//    |n.e| = c (kContourGrazing, 0.1) changes across one pixel, footprint
//    · sqrt(1 - c^2) / c, about 10 pixel footprints, and at least
//    kContourMinJumpVoxels voxels (the mesh's own voxel-sized facets at a
//    fine raster). Steeper than that is within ~6 degrees of the contour
//    generator itself, where the contour is anyway.
//    A pair whose far side's ray first met the surface outside the domain
//    within that threshold of the near side's depth is the edge of a cut
//    (a clip or region boundary), not an occluding contour: not counted.
// 2. The drawing: the strokes' centre lines rasterised 1 pixel wide.
// 3. Agreement: exact Euclidean distance transforms of both rasters;
//    precision = drawn pixels within `tolerance` pixels of a truth pixel,
//    recall = truth pixels within `tolerance` of a drawn pixel.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "view/camera.h"
#include "view/ray_truth.h"

namespace vf {

constexpr double kContourGrazing = 0.1;
constexpr double kContourMinJumpVoxels = 1.0;

// The raster: width x height pixels of `pixel` camera-page points each,
// pixel (u, v) covering [u, u+1) x [v, v+1) pixels from the page's corner.
struct ContourGrid {
  int width = 0, height = 0;
  double pixel = 1.0;
  size_t size() const { return size_t(width) * size_t(height); }
};
// `across` pixels along the longer side of the camera's page; BadInput for
// fewer than 16 or more than 16384.
ContourGrid contourGrid(const Camera& cam, int across);

// The depth difference between 4-neighbours above which the surface is
// taken to be interrupted there, at `depth` (window units), as above.
double contourJumpThreshold(const Camera& cam, const ContourGrid& g, double depth, double voxel);

// 1 where the truth has a visible occluding contour (step 1 above).
std::vector<uint8_t> truthContours(const std::vector<IsoSurfaceTruth::PrimaryHit>& hits, const ContourGrid& g,
                                   const Camera& cam, double voxel);

// A truth raster made on a finer grid (the same page, `fine` pixels an
// integer fraction of `coarse` ones) brought to the coarse one: a coarse
// pixel is a contour pixel when any fine pixel inside it is. Rays at pixel
// centres alone miss what is thinner than a pixel (a fin of bone, the gap
// between two leaves) though a contour of it shows on the page; cast at
// several rays a pixel, the truth sees it.
std::vector<uint8_t> coarsenContours(const std::vector<uint8_t>& fine, const ContourGrid& fineGrid,
                                     const ContourGrid& coarse);

// A drawn stroke's points, camera-page points (the printable box's
// coordinates, as visualisers draw).
using ContourPolyline = std::vector<std::array<float, 2>>;
// 1 on every pixel a polyline's centre line crosses (Bresenham between its
// points' pixels; a single-point polyline marks its pixel).
std::vector<uint8_t> rasterisePolylines(const std::vector<ContourPolyline>& lines, const ContourGrid& g);

// Per pixel, the Euclidean distance in pixels to the nearest `on` pixel
// (exact, Felzenszwalb & Huttenlocher); +inf everywhere when none is on.
std::vector<float> distanceTransform(const std::vector<uint8_t>& on, const ContourGrid& g);

struct ContourAgreement {
  size_t drawn = 0, truth = 0;
  size_t drawnNearTruth = 0, truthNearDrawn = 0;
  // Nothing drawn is nothing wrong (1); nothing to find is nothing missed (1).
  double precision() const { return drawn ? double(drawnNearTruth) / double(drawn) : 1.0; }
  double recall() const { return truth ? double(truthNearDrawn) / double(truth) : 1.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};
ContourAgreement compareContours(const std::vector<uint8_t>& drawn, const std::vector<uint8_t>& truth,
                                 const ContourGrid& g, double tolerance);

// Where they disagree, as 8-bit RGB rows top to bottom: white background,
// drawn pixels near the truth black, drawn pixels with no truth near red,
// truth pixels with nothing drawn near blue (agreed truth pixels stay white
// under no drawn pixel).
std::vector<uint8_t> disagreementImage(const std::vector<uint8_t>& drawn, const std::vector<uint8_t>& truth,
                                       const ContourGrid& g, double tolerance);

// The strokes' count and lengths, millimetres on the page.
struct PathLengths {
  size_t paths = 0;
  double medianMm = 0.0, totalMm = 0.0;
};
PathLengths pathLengths(const std::vector<ContourPolyline>& lines);

}  // namespace vf
