// Synthetic volumes: the embedded default data (a CT-like head) and analytic
// test shapes whose iso-surface and curvature are known exactly.
//
// Every phantom is a size^3 uint8 volume (values 0..255 stored as floats,
// spacing 1) generated voxel by voxel from (shape, size, seed) alone, so the
// bytes are identical on any machine and for any thread count: noise comes
// from a counter-based hash of (seed, voxel index), and the per-voxel path
// uses only IEEE-exact operations (+ - * / sqrt, no libm transcendentals).
// (A compiler that fuses a*b+c into FMA could, in principle, move a value
// across a rounding boundary; x86-64 builds without -march do not.)
//
// Head orientation, in index/window axes:
//   +x  the head's left      (left-right symmetric)
//   -y  anterior: the face, nose and chin point towards -y
//   +z  superior: the crown is near z = 1, the neck stump near z = 0
// Tissue values (before noise of sigma ~2.5 grey levels):
//   air 4, skin/soft tissue 80, brain 104..114 (darker deep inside),
//   vessels 170, bone 222 (skull, mandible, cervical vertebrae),
//   air-filled frontal sinus, nasal cavity and airway 4.
// The skull is ~0.09 of the head's half-width thick at the back and the
// forehead and ~0.035 at the temples. Edges are smoothsteps about one voxel
// either side of each interface, so iso-surfaces are smooth.
//
// head-labels is the same head as a label map (HeadLabel below), for scenes
// that draw a scan with its segmentation.
// Analytic shapes (noise-free; the seed is ignored):
//   value = 255 * clamp(0.5 - d / w, 0, 1), d the signed distance in voxels
//   and w = 4 voxels, so the 127.5 iso-surface is the exact shape.
//   Sphere   centre (0.5,0.5,0.5), radius 0.35 (window units)
//   Cylinder axis along z through (0.5,0.5), radius 0.3; it runs through the
//            whole volume (no caps), so the surface is open at z = 0 and 1
//   Torus    axis along z, centre (0.5,0.5,0.5), major radius 0.28, tube 0.12
//   Box      centre (0.5,0.5,0.5), half-size 0.3125 along each axis, edges and
//            corners rounded with radius 0.08: six flat faces that lie along
//            the sampling grid, where a brute-force lattice survives as moiré
// Window coordinates follow Volume: index * spacing / ((size-1) * spacing).
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include <openvdb/math/Vec3.h>

#include "volume/voxel_data.h"

namespace vf {

enum class PhantomShape { Head, HeadLabels, Sphere, Cylinder, Torus, Box };

// HeadLabels: the head's tissues as a label map (uint8, noise-free, each
// voxel the tissue that covers most of it): 0 air, and these.
enum class HeadLabel { Skin = 1, Brain = 2, Vessels = 3, Bone = 4 };
constexpr const char* kHeadLabelNames[] = {"air", "skin", "brain", "vessels", "bone"};

// "head", "sphere", "cylinder", "torus", "box" (case-insensitive). BadInput listing
// the valid names otherwise.
PhantomShape parsePhantomShape(const std::string& name);
const char* phantomShapeName(PhantomShape shape);
// "head, sphere, cylinder, torus, box", for help texts and messages.
std::string phantomShapeNames();

constexpr int kMinPhantomSize = 16;
constexpr int kMaxPhantomSize = 1024;

// A size^3 uint8 volume, source "phantom:<shape>". BadInput for sizes outside
// kMinPhantomSize..kMaxPhantomSize.
// threads: 0 = all cores; the result does not depend on it.
VoxelData makePhantom(PhantomShape shape, int size, uint64_t seed = 1, int threads = 0);

// A phantom sampled as a scanner samples a patient, for tests and
// measurements of anisotropic, oblique scans (docs/scan-smoothing.md): the
// head (or a sphere of radius 84 mm) at a fixed size in patient mm — one
// head unit (phantom.cpp's -1..1 box) is kScanPhantomMmPerUnit mm, so the
// head is about 170 x 200 x 215 mm — on a grid of `spacing` mm whose axes
// are tilted by obliqueDegrees about the left-right axis, then turned by
// half that about the superior axis (the direction matrix; LPS). Each voxel
// is the mean of the tissue over its box, sampled about every mm (partial
// volume, as a thick slice records), with interfaces 0.75 mm either side,
// so a coarse grid shows the slice staircase a real scan does. uint8, the
// head's tissue values and noise (phantom.h above; the sphere: 255 inside,
// no noise, its surface at 127.5). The grid covers what is not air with two
// coarse voxels to spare. Deterministic for any thread count; cos and sin
// of the angle are computed once per volume. BadInput for other shapes, a
// spacing outside 0.25..20 mm or an angle outside -90..90 degrees.
constexpr double kScanPhantomMmPerUnit = 120.0;
struct ScanPhantomGrid {
  openvdb::math::Vec3d spacing{1.0, 1.0, 1.0};  // mm along each index axis
  double obliqueDegrees = 0.0;
};
VoxelData makeScanPhantom(PhantomShape shape, const ScanPhantomGrid& grid, uint64_t seed = 1, int threads = 0);

// Geometry of an analytic shape in window coordinates.
struct AnalyticShape {
  double radius = 0.0;       // sphere / cylinder radius, torus tube radius, box edge rounding
  double majorRadius = 0.0;  // torus: distance from the axis to the tube centre; box: half-size
  openvdb::math::Vec3d centre{0.5, 0.5, 0.5};
};

// BadInput for Head, which has no analytic surface.
AnalyticShape analyticShape(PhantomShape shape, int size);
// Signed distance (window units, negative inside) from windowPos to the
// shape's 127.5 iso-surface.
double analyticSignedDistance(PhantomShape shape, const AnalyticShape& geometry,
                              const openvdb::math::Vec3d& windowPos);
// Principal curvatures {k1 >= k2} (1 / window units) at the surface point
// nearest windowPos, positive where the surface bends away from its outward
// normal (a sphere is positive). Sphere 1/R, 1/R; cylinder 1/R, 0; torus 1/r
// and cos(v) / (R + r cos(v)), v the angle around the tube from its outer
// equator. Box: 0, 0 on the faces, 1/r, 0 along the edges, 1/r, 1/r at the
// corners.
std::array<double, 2> principalCurvatures(PhantomShape shape, const AnalyticShape& geometry,
                                          const openvdb::math::Vec3d& windowPos);

}  // namespace vf
