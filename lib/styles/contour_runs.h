// From traced contour curves and the per-point answer "does the view see
// it" to page polylines: the runs of seen points, a closed curve seen all
// round as one closed line and one seen across its seam as one run.
#pragma once
#include <cstdint>
#include <vector>

#include "styles/contour_tracer.h"
#include "styles/stroke_chains.h"
#include "view/camera.h"

namespace vf {

// Closes gaps of at most `maxGap` unseen points between seen ones along a
// curve: at that grain a hidden point is the test's (a pixel of the ID
// buffer, a voxel corner the walk grazes), not an occluder, and keeping it
// would cut an outline into dashes. `seen` holds the curves' points in order.
void closeSmallGaps(const std::vector<ContourCurve>& curves, size_t maxGap, std::vector<uint8_t>& seen);

// The seen runs as page polylines (two points or more), each with its mean
// depth. `drawn` (same layout as `seen`; null = the curves' own points)
// gives the positions to project.
std::vector<PagePolyline> seenRuns(const std::vector<ContourCurve>& curves, const std::vector<uint8_t>& seen,
                                   const Camera& cam, const std::vector<Vec3d>* drawn = nullptr);

}  // namespace vf
