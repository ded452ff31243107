// Synthetic volumes: a CT-like head built from smoothed signed-distance
// primitives, and analytic shapes with exact iso-surfaces. See phantom.h for
// the orientation, tissue values and the determinism rules this file keeps
// (per-voxel arithmetic is + - * / sqrt only; noise is a counter hash).
#include "volume/phantom.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/geometry.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/text.h"

namespace vf {

namespace {

// ---------------------------------------------------------------- noise

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Approximately standard-normal: the sum of four 16-bit uniforms from one
// hash of (seed, index). Exact integer work until one final scaling, so every
// machine produces the same double.
double gaussianNoise(uint64_t seedKey, uint64_t index) {
  const uint64_t h = splitmix64(seedKey + index * 0x9E3779B97F4A7C15ull);
  const int64_t sum = int64_t(h & 0xFFFF) + int64_t((h >> 16) & 0xFFFF) +
                      int64_t((h >> 32) & 0xFFFF) + int64_t(h >> 48);
  // Four uniforms on 0..65535 have mean 131070 and sigma 65536/sqrt(3).
  constexpr double kInvSigma = 1.0 / 37837.22662233055;
  return double(2 * sum - 262140) * 0.5 * kInvSigma;
}

// ---------------------------------------------------------------- shaping

double clamp01(double t) { return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t); }
double mix(double a, double b, double t) { return a + (b - a) * t; }
double square(double x) { return x * x; }

double smoothstep01(double t) {
  t = clamp01(t);
  return t * t * (3.0 - 2.0 * t);
}

// Fraction of a voxel inside a surface at signed distance d (negative
// inside): 1 deep inside, 0 outside, a smoothstep over +-w so interfaces are
// about two voxels wide and iso-surfaces come out smooth, not staircased.
double coverage(double d, double w) { return smoothstep01(0.5 - d / (2.0 * w)); }

// Polynomial smooth minimum: blends two distance fields over a band of k so
// joins (face to cranium, neck to jaw) have no crease.
double smoothUnion(double a, double b, double k) {
  const double h = clamp01(0.5 + 0.5 * (b - a) / k);
  return mix(b, a, h) - k * h * (1.0 - h);
}
double smoothIntersection(double a, double b, double k) { return -smoothUnion(-a, -b, k); }

// Approximate signed distance to an ellipsoid, optionally tilted about the x
// axis; accurate near the surface, which is all the edge smoothing needs
// (Quilez's k0*(k0-1)/k1). Reciprocal axes are precomputed because this runs
// a dozen times per voxel and divisions would dominate the generation time.
class Ellipsoid {
 public:
  Ellipsoid(const Vec3d& centre, const Vec3d& axes, double cosTilt = 1.0, double sinTilt = 0.0)
      : centre_(centre), cos_(cosTilt), sin_(sinTilt) {
    for (int a = 0; a < 3; ++a) {
      inv_[a] = 1.0 / axes[a];
      inv2_[a] = inv_[a] * inv_[a];
    }
    minAxis_ = std::min({axes[0], axes[1], axes[2]});
  }

  double distance(const Vec3d& p) const {
    const double x = p[0] - centre_[0], y0 = p[1] - centre_[1], z0 = p[2] - centre_[2];
    const double y = cos_ * y0 - sin_ * z0, z = sin_ * y0 + cos_ * z0;
    const double k0 = std::sqrt(square(x * inv_[0]) + square(y * inv_[1]) + square(z * inv_[2]));
    const double k1 = std::sqrt(square(x * inv2_[0]) + square(y * inv2_[1]) + square(z * inv2_[2]));
    if (k1 == 0.0) return -minAxis_;
    return k0 * (k0 - 1.0) / k1;
  }

  // Direction from the centre, scaled to the unit sphere: where on the
  // ellipsoid a point lies, independent of its size.
  Vec3d normalisedOffset(const Vec3d& p) const {
    return Vec3d((p[0] - centre_[0]) * inv_[0], (p[1] - centre_[1]) * inv_[1],
                 (p[2] - centre_[2]) * inv_[2]);
  }

 private:
  Vec3d centre_, inv_, inv2_;
  double minAxis_, cos_, sin_;
};

Vec3d mirrorX(const Vec3d& p) { return Vec3d(-p[0], p[1], p[2]); }

// Vertical cylinder with rounded rims, elliptical cross-section rx x ry.
double roundedColumnDistance(const Vec3d& p, double cx, double cy, double rx, double ry,
                             double z0, double z1, double round) {
  const double qx = (p[0] - cx) / rx, qy = (p[1] - cy) / ry;
  const double radial = (std::sqrt(qx * qx + qy * qy) - 1.0) * std::min(rx, ry) + round;
  const double axial = std::max(z0 - p[2], p[2] - z1) + round;
  const double outside = std::sqrt(square(std::max(radial, 0.0)) + square(std::max(axial, 0.0)));
  return outside + std::min(std::max(radial, axial), 0.0) - round;
}

double segmentDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a, ap = p - a;
  const double t = clamp01(ap.dot(ab) / ab.dot(ab));
  return (ap - ab * t).length();
}

// A tube along a polyline, with a bounding box so most voxels skip it.
struct Tube {
  std::vector<Vec3d> points;
  double radius = 0.0;
  Vec3d lo, hi;

  double distance(const Vec3d& p) const {
    for (int a = 0; a < 3; ++a)
      if (p[a] < lo[a] || p[a] > hi[a]) return 1.0;  // far away: outside every edge band
    double d = segmentDistance(p, points[0], points[1]);
    for (size_t i = 2; i < points.size(); ++i)
      d = std::min(d, segmentDistance(p, points[i - 1], points[i]));
    return d - radius;
  }
};

Tube makeTube(std::vector<Vec3d> points, double radius, double margin) {
  Tube t;
  t.points = std::move(points);
  t.radius = radius;
  t.lo = t.hi = t.points[0];
  for (const Vec3d& q : t.points)
    for (int a = 0; a < 3; ++a) {
      t.lo[a] = std::min(t.lo[a], q[a]);
      t.hi[a] = std::max(t.hi[a], q[a]);
    }
  const double pad = radius + margin;
  t.lo -= Vec3d(pad);
  t.hi += Vec3d(pad);
  return t;
}

// A quadratic Bezier sampled into a polyline: smooth bends from three
// control points, using only exact arithmetic.
Tube bentTube(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, double radius, double margin) {
  constexpr int kSegments = 12;
  std::vector<Vec3d> pts;
  for (int s = 0; s <= kSegments; ++s) {
    const double t = double(s) / kSegments, r = 1.0 - t;
    pts.push_back(p0 * (r * r) + p1 * (2.0 * t * r) + p2 * (t * t));
  }
  return makeTube(std::move(pts), radius, margin);
}

// ---------------------------------------------------------------- the head
//
// Geometry lives in "head units": u = 2 * window - 1, so the volume spans
// -1..1 on every axis. Lengths below are in these units (size 128: one voxel
// is 2/127 = 0.0157).

constexpr double kAir = 4.0, kSoft = 80.0, kBone = 222.0, kVessel = 170.0;
constexpr int kLabelAir = 0, kLabelSkin = int(HeadLabel::Skin), kLabelBrain = int(HeadLabel::Brain),
              kLabelVessels = int(HeadLabel::Vessels), kLabelBone = int(HeadLabel::Bone);
constexpr double kCortex = 114.0, kDeepBrain = 104.0;
constexpr double kNoiseSigma = 2.5;

constexpr double kSkin = 0.05;   // skin + scalp over the skull
constexpr double kBase = 0.06;   // skull-base thickness
// Skull base plane z = kBaseZ - kBaseSlope * y: high behind the face, low at
// the back, as the anterior and posterior cranial fossae are.
constexpr double kBaseZ = -0.30, kBaseSlope = 0.45;
// Bone kept between the frontal sinus and the brain.
constexpr double kSinusWall = 0.035;
// Nose tilt: 25 degrees about x, as literals so no libm result is involved.
constexpr double kCos25 = 0.9063077870366499, kSin25 = 0.4226182617406994;

// Bounding box of everything that is not air (edges add two voxels).
const Vec3d kHeadLo(-0.70, -0.84, -0.94), kHeadHi(0.70, 0.84, 0.86);

class HeadModel {
 public:
  // `edge`: the interfaces' half-width in head units; 0 = one voxel of a
  // size^3 phantom.
  HeadModel(int size, uint64_t seed, double edge = 0.0)
      : n_(size), voxel_(edge > 0.0 ? edge : 2.0 / double(size - 1)), seedKey_(splitmix64(seed)),
        // Cranium: the skin surface of the brain case; skull and brain are
        // offsets of it, cut from below by the tilted skull base.
        cranium_({0.0, 0.08, 0.22}, {0.62, 0.74, 0.62}),
        face_({0.0, -0.20, -0.15}, {0.50, 0.48, 0.42}),
        jaw_({0.0, -0.20, -0.45}, {0.42, 0.42, 0.28}),
        chin_({0.0, -0.50, -0.60}, {0.20, 0.11, 0.12}),
        // Tilted forward so the tip sits low and proud of the face.
        nose_({0.0, -0.67, -0.10}, {0.075, 0.11, 0.19}, kCos25, kSin25),
        eyes_{Ellipsoid({0.21, -0.69, 0.07}, {0.12, 0.07, 0.07}),
              Ellipsoid({-0.21, -0.69, 0.07}, {0.12, 0.07, 0.07})},
        ears_{Ellipsoid({0.61, 0.10, 0.02}, {0.06, 0.13, 0.18}),
              Ellipsoid({-0.61, 0.10, 0.02}, {0.06, 0.13, 0.18})},
        nasalCavity_({0.0, -0.42, -0.20}, {0.07, 0.20, 0.10}),
        // Frontal sinus: air inside the thick frontal bone.
        sinus_({0.0, -0.53, 0.16}, {0.15, 0.035, 0.075}) {
    baseNorm_ = 1.0 / std::sqrt(1.0 + kBaseSlope * kBaseSlope);
    headLo_ = kHeadLo - Vec3d(2.0 * voxel_);
    headHi_ = kHeadHi + Vec3d(2.0 * voxel_);
    buildTubes();
  }

  // Raw value (before rounding) at voxel (i, j, k).
  double value(int i, int j, int k) const {
    const uint64_t index = (uint64_t(k) * n_ + uint64_t(j)) * n_ + uint64_t(i);
    const Vec3d p(i * voxel_ - 1.0, j * voxel_ - 1.0, k * voxel_ - 1.0);
    return tissue(p) + kNoiseSigma * gaussianNoise(seedKey_, index);
  }
  // Noise-free value at p in head units (the scan phantoms sample it).
  double tissueAt(const Vec3d& p) const { return tissue(p); }
  // The tissue label of voxel (i, j, k), noise-free.
  int label(int i, int j, int k) const {
    int l = kLabelAir;
    tissue(Vec3d(i * voxel_ - 1.0, j * voxel_ - 1.0, k * voxel_ - 1.0), &l);
    return l;
  }

 private:
  int n_;
  double voxel_;  // one voxel in head units: the edge half-width
  uint64_t seedKey_;
  double baseNorm_;
  Vec3d headLo_, headHi_;
  Ellipsoid cranium_, face_, jaw_, chin_, nose_, eyes_[2], ears_[2], nasalCavity_, sinus_;
  std::vector<Tube> vessels_, facialBones_, airway_;

  void buildTubes() {
    const double m = 2.0 * voxel_;
    // Arteries: a midline arc and a mirrored pair of lateral arcs from the
    // skull base up over the hemispheres, plus a pair running back.
    vessels_.push_back(
        bentTube({0.0, -0.30, 0.05}, {0.0, -0.25, 0.62}, {0.0, 0.35, 0.55}, 0.022, m));
    for (double s : {1.0, -1.0}) {
      vessels_.push_back(bentTube({0.08 * s, -0.05, 0.0}, {0.45 * s, -0.05, 0.10},
                                  {0.33 * s, 0.25, 0.45}, 0.022, m));
      vessels_.push_back(bentTube({0.04 * s, 0.05, -0.05}, {0.25 * s, 0.45, 0.0},
                                  {0.10 * s, 0.55, 0.30}, 0.018, m));
    }
    // Facial bones, kept simple: the mandible (a U from each jaw joint down
    // to the angle and forward to the chin, doubled into a plate where it
    // carries teeth) and the upper-jaw arch, so the profile has a jaw.
    const Vec3d joint(0.40, 0.02, -0.12), angle(0.33, -0.02, -0.48), body(0.24, -0.34, -0.60),
        chin(0.0, -0.50, -0.64);
    const Vec3d up(0.0, 0.0, 0.05);
    facialBones_.push_back(makeTube({joint, angle, body, chin, mirrorX(body), mirrorX(angle),
                                     mirrorX(joint)}, 0.04, m));
    facialBones_.push_back(makeTube({body + up, chin + up, mirrorX(body) + up}, 0.04, m));
    const Vec3d molar(0.30, -0.10, -0.30), canine(0.26, -0.38, -0.34), incisor(0.0, -0.54, -0.36);
    facialBones_.push_back(
        makeTube({molar, canine, incisor, mirrorX(canine), mirrorX(molar)}, 0.04, m));
    // Airway: pharynx down the neck, bending forward into the nasal cavity.
    airway_.push_back(makeTube({{0.0, -0.02, -0.84}, {0.0, -0.02, -0.36}, {0.0, -0.22, -0.22}},
                               0.05, m));
  }

  // Skin surface: cranium, face, jaw, chin, nose, ears and neck blended
  // together, less the eye sockets. `cranium` is cranium_.distance(p).
  double bodyDistance(const Vec3d& p, double cranium) const {
    double d = smoothUnion(cranium, face_.distance(p), 0.10);
    d = smoothUnion(d, jaw_.distance(p), 0.08);
    d = smoothUnion(d, chin_.distance(p), 0.10);
    // Shallow eye sockets give the face a front in surface renderings.
    d = smoothIntersection(d, -std::min(eyes_[0].distance(p), eyes_[1].distance(p)), 0.04);
    d = smoothUnion(d, nose_.distance(p), 0.05);
    d = smoothUnion(d, std::min(ears_[0].distance(p), ears_[1].distance(p)), 0.03);
    d = smoothUnion(d, roundedColumnDistance(p, 0.0, 0.16, 0.34, 0.32, -0.92, -0.10, 0.06), 0.12);
    return d;
  }

  // Positive below the skull base plane.
  double belowBase(const Vec3d& p) const {
    return (kBaseZ - kBaseSlope * p[1] - p[2]) * baseNorm_;
  }

  // Skull thickness by direction from the cranium centre: thick front and
  // back (forehead, occiput), thin at the temples, as in a real skull.
  double skullThickness(const Vec3d& p) const {
    const Vec3d q = cranium_.normalisedOffset(p);
    const double r2 = q.lengthSqr();
    const double ny2 = r2 > 0.0 ? q[1] * q[1] / r2 : 0.0;
    return 0.035 + 0.055 * ny2;
  }

  double spineDistance(const Vec3d& p) const {
    const double reach = 0.1 + 2.0 * voxel_;
    if (std::abs(p[0]) > reach || std::abs(p[1] - 0.24) > reach || p[2] > -0.39 + reach) return 1.0;
    // Four vertebral bodies with disc gaps between them.
    double d = 1.0;
    for (int v = 0; v < 4; ++v) {
      const double z0 = -0.86 + 0.125 * v;
      d = std::min(d, roundedColumnDistance(p, 0.0, 0.24, 0.09, 0.08, z0, z0 + 0.09, 0.02));
    }
    return d;
  }

  static double nearest(const std::vector<Tube>& tubes, const Vec3d& p) {
    double d = 1.0;
    for (const Tube& t : tubes) d = std::min(d, t.distance(p));
    return d;
  }

  // `label`, when given, gets the tissue that covers most of the voxel
  // (HeadLabel), following the same mixes as the value.
  static void mark(int& l, double cover, int label) {
    if (cover >= 0.5) l = label;
  }

  double tissue(const Vec3d& p, int* label = nullptr) const {
    int dummy = 0;
    int& l = label ? *label : dummy;
    l = kLabelAir;
    for (int a = 0; a < 3; ++a)
      if (p[a] < headLo_[a] || p[a] > headHi_[a]) return kAir;
    const double w = voxel_;
    const double cranium = cranium_.distance(p);
    const double body = bodyDistance(p, cranium);
    const double inBody = coverage(body, w);
    if (inBody == 0.0) return kAir;
    double v = mix(kAir, kSoft, inBody);
    mark(l, inBody, kLabelSkin);

    // Internal structures are clipped to stay under the skin. Smooth unions
    // never exceed either input, so with no room under the skin there is no
    // skull either and the voxel is plain soft tissue.
    const double underSkin = coverage(body + 0.6 * kSkin, w);
    if (underSkin == 0.0) return v;
    const double air = std::min(nearest(airway_, p), nasalCavity_.distance(p));
    v = mix(v, kAir, coverage(air, w) * underSkin);
    mark(l, coverage(air, w) * underSkin, kLabelAir);
    const double otherBone = std::min(nearest(facialBones_, p), spineDistance(p));
    v = mix(v, kBone, coverage(otherBone, w) * underSkin);
    mark(l, coverage(otherBone, w) * underSkin, kLabelBone);
    if (cranium + kSkin >= w) return v;  // outside the skull

    const double below = belowBase(p);
    const double skullOuter = smoothIntersection(cranium + kSkin, below, 0.03);
    v = mix(v, kBone, coverage(skullOuter, w));
    mark(l, coverage(skullOuter, w), kLabelBone);
    const double sinus = sinus_.distance(p);
    double brain = smoothIntersection(cranium + kSkin + skullThickness(p), below + kBase, 0.03);
    brain = std::max(brain, kSinusWall - sinus);
    const double inBrain = coverage(brain, w);
    if (inBrain > 0.0) {
      // Cortex slightly brighter than the deep (white) matter.
      const double depth = smoothstep01((-brain - 0.06) / 0.12);
      v = mix(v, mix(kCortex, kDeepBrain, depth), inBrain);
      mark(l, inBrain, kLabelBrain);
      v = mix(v, kVessel, coverage(nearest(vessels_, p), w) * inBrain);
      mark(l, coverage(nearest(vessels_, p), w) * inBrain, kLabelVessels);
    }
    mark(l, coverage(sinus, w), kLabelAir);
    return mix(v, kAir, coverage(sinus, w));
  }
};

// ---------------------------------------------------------------- analytic

constexpr double kRampVoxels = 4.0;  // width of the analytic shapes' 0..255 ramp

double analyticValue(PhantomShape shape, const AnalyticShape& g, const Vec3d& p, int size) {
  const double d = analyticSignedDistance(shape, g, p) * double(size - 1);
  return 255.0 * clamp01(0.5 - d / kRampVoxels);
}

// ---------------------------------------------------------------- driver

void checkSize(int size) {
  if (size < kMinPhantomSize || size > kMaxPhantomSize)
    badInput("phantom size " + std::to_string(size) + " is out of range: must be " +
             std::to_string(kMinPhantomSize) + ".." + std::to_string(kMaxPhantomSize));
}

// Fills slices k = first, first + stride, ... Each voxel depends only on its
// own index, so how slices are shared out cannot change the result.
// Slices are independent, so any split over threads gives the same bytes.
template <typename ValueFn>
void fillParallel(std::vector<float>& out, int n, int threads, const ValueFn& fn) {
  parallelFor(size_t(n), resolveThreads(threads), [&](size_t kb, size_t ke) {
    for (int k = int(kb); k < int(ke); ++k)
      for (int j = 0; j < n; ++j) {
        float* row = out.data() + (size_t(k) * n + size_t(j)) * n;
        for (int i = 0; i < n; ++i) {
          const double v = std::floor(fn(i, j, k) + 0.5);
          row[i] = float(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v));
        }
      }
  });
}

}  // namespace

PhantomShape parsePhantomShape(const std::string& name) {
  std::string lower;
  for (char c : name) lower += char(std::tolower(static_cast<unsigned char>(c)));
  for (PhantomShape s : {PhantomShape::Head, PhantomShape::HeadLabels, PhantomShape::Sphere, PhantomShape::Cylinder,
                         PhantomShape::Torus, PhantomShape::Box})
    if (lower == phantomShapeName(s)) return s;
  badInput("unknown phantom shape \"" + name + "\" (valid: " + phantomShapeNames() + ")");
}

const char* phantomShapeName(PhantomShape shape) {
  switch (shape) {
    case PhantomShape::Head: return "head";
    case PhantomShape::HeadLabels: return "head-labels";
    case PhantomShape::Sphere: return "sphere";
    case PhantomShape::Cylinder: return "cylinder";
    case PhantomShape::Torus: return "torus";
    case PhantomShape::Box: return "box";
  }
  return "?";
}

std::string phantomShapeNames() { return "head, head-labels, sphere, cylinder, torus, box"; }

VoxelData makePhantom(PhantomShape shape, int size, uint64_t seed, int threads) {
  checkSize(size);
  VoxelData data;
  const size_t n = size_t(size);
  data.dims = {n, n, n};
  data.type = ScalarType::UInt8;
  data.formatRange = {0.0, 255.0};
  data.source = std::string("phantom:") + phantomShapeName(shape);
  data.values.assign(n * n * n, 0.0f);
  if (shape == PhantomShape::HeadLabels) {
    const HeadModel head(size, seed);
    fillParallel(data.values, size, threads, [&](int i, int j, int k) { return double(head.label(i, j, k)); });
  } else if (shape == PhantomShape::Head) {
    const HeadModel head(size, seed);
    fillParallel(data.values, size, threads, [&](int i, int j, int k) { return head.value(i, j, k); });
  } else {
    const AnalyticShape g = analyticShape(shape, size);
    const double inv = 1.0 / double(size - 1);
    fillParallel(data.values, size, threads, [&](int i, int j, int k) {
      return analyticValue(shape, g, Vec3d(i * inv, j * inv, k * inv), size);
    });
  }
  return data;
}

VoxelData makeScanPhantom(PhantomShape shape, const ScanPhantomGrid& grid, uint64_t seed, int threads) {
  if (shape != PhantomShape::Head && shape != PhantomShape::Sphere)
    badInput(std::string("a phantom on a scan grid (--spacing, --oblique) is a head or a sphere, not ") +
             phantomShapeName(shape));
  for (int a = 0; a < 3; ++a)
    if (!(grid.spacing[a] >= 0.25 && grid.spacing[a] <= 20.0))
      badInput("phantom spacing " + formatNumber(grid.spacing[a]) + " mm along axis " + std::to_string(a) +
               " is out of range: must be 0.25..20 mm");
  if (!(std::abs(grid.obliqueDegrees) <= 90.0))
    badInput("phantom oblique angle " + formatNumber(grid.obliqueDegrees) + " degrees is out of range: must be -90..90");
  const double unit = kScanPhantomMmPerUnit;
  // Axes tilted by θ about left-right (oblique axial), then θ/2 about superior.
  const double t = grid.obliqueDegrees * M_PI / 180.0;
  const double ct = std::cos(t), st = std::sin(t), cz = std::cos(0.5 * t), sz = std::sin(0.5 * t);
  const openvdb::math::Mat3d rx(1.0, 0.0, 0.0, 0.0, ct, -st, 0.0, st, ct), rz(cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0);
  const openvdb::math::Mat3d r = rz * rx;  // column a: the world direction of index axis a
  // The box (mm) to cover: what is not air, with two coarse voxels to spare.
  const double margin = 2.0 * std::max({grid.spacing[0], grid.spacing[1], grid.spacing[2]});
  const double sphereRadius = 0.7;
  const Vec3d boxLo = shape == PhantomShape::Head ? kHeadLo * unit : Vec3d(-sphereRadius * unit);
  const Vec3d boxHi = shape == PhantomShape::Head ? kHeadHi * unit : Vec3d(sphereRadius * unit);
  Vec3d qlo(std::numeric_limits<double>::max()), qhi(-std::numeric_limits<double>::max());
  for (int c = 0; c < 8; ++c) {
    const Vec3d p((c & 1) ? boxHi[0] : boxLo[0], (c & 2) ? boxHi[1] : boxLo[1], (c & 4) ? boxHi[2] : boxLo[2]);
    for (int a = 0; a < 3; ++a) {
      const double q = r[0][a] * p[0] + r[1][a] * p[1] + r[2][a] * p[2];  // (Rᵀp)_a
      qlo[a] = std::min(qlo[a], q - margin);
      qhi[a] = std::max(qhi[a], q + margin);
    }
  }
  VoxelData data;
  std::array<int, 3> sub{};
  for (int a = 0; a < 3; ++a) {
    data.dims[size_t(a)] = size_t(std::ceil((qhi[a] - qlo[a]) / grid.spacing[a])) + 1;
      // Partial volume: each voxel is the mean over its box, sampled every ~mm.
    sub[size_t(a)] = std::max(2, int(std::ceil(grid.spacing[a] / 1.0)));
  }
  data.spacing = grid.spacing;
  data.direction = r;
  data.origin = r * qlo;
  data.type = ScalarType::UInt8;
  data.formatRange = {0.0, 255.0};
  char src[120];
  std::snprintf(src, sizeof src, "phantom:%s %gx%gx%gmm oblique %gdeg", phantomShapeName(shape), grid.spacing[0],
                grid.spacing[1], grid.spacing[2], grid.obliqueDegrees);
  data.source = src;
  const size_t nx = data.dims[0], ny = data.dims[1], nz = data.dims[2];
  data.values.assign(nx * ny * nz, 0.0f);
  const double edge = 0.75 / unit;  // sharp against the voxels, smooth against the sub-samples
  const HeadModel head(128, seed, edge);
  const uint64_t seedKey = splitmix64(seed);
  const int samples = sub[0] * sub[1] * sub[2];
  auto tissue = [&](const Vec3d& u) {
    if (shape == PhantomShape::Head) return head.tissueAt(u);
    return 255.0 * coverage(u.length() - sphereRadius, edge);
  };
  parallelFor(nz, resolveThreads(threads), [&](size_t kb, size_t ke) {
    for (size_t k = kb; k < ke; ++k)
      for (size_t j = 0; j < ny; ++j)
        for (size_t i = 0; i < nx; ++i) {
          const size_t index = i + nx * (j + ny * k);
          double sum = 0.0;
          for (int c = 0; c < sub[2]; ++c)
            for (int b = 0; b < sub[1]; ++b)
              for (int a = 0; a < sub[0]; ++a) {
                // Sub-sample offsets (m + 0.5) / s - 0.5 of a voxel.
                const Vec3d q(qlo[0] + (double(i) + (a + 0.5) / sub[0] - 0.5) * grid.spacing[0],
                              qlo[1] + (double(j) + (b + 0.5) / sub[1] - 0.5) * grid.spacing[1],
                              qlo[2] + (double(k) + (c + 0.5) / sub[2] - 0.5) * grid.spacing[2]);
                sum += tissue((r * q) / unit);
              }
          const double v = std::floor(
              sum / samples + (shape == PhantomShape::Head ? kNoiseSigma * gaussianNoise(seedKey, index) : 0.0) + 0.5);
          data.values[index] = float(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v));
        }
  });
  return data;
}

AnalyticShape analyticShape(PhantomShape shape, int size) {
  checkSize(size);
  AnalyticShape g;
  switch (shape) {
    case PhantomShape::Head:
    case PhantomShape::HeadLabels: badInput("the head phantom has no analytic surface");
    case PhantomShape::Sphere: g.radius = 0.35; break;
    case PhantomShape::Cylinder: g.radius = 0.3; break;
    case PhantomShape::Torus: g.radius = 0.12; g.majorRadius = 0.28; break;
    // Faces off the half-voxel planes of common sizes, so the face is flat
    // along the grid but not exactly on its samples.
    case PhantomShape::Box: g.radius = 0.08; g.majorRadius = 0.3125; break;
  }
  return g;
}

double analyticSignedDistance(PhantomShape shape, const AnalyticShape& g, const Vec3d& w) {
  const Vec3d q = w - g.centre;
  const double axial = std::sqrt(q[0] * q[0] + q[1] * q[1]);  // distance from the z axis
  switch (shape) {
    case PhantomShape::Sphere: return q.length() - g.radius;
    case PhantomShape::Cylinder: return axial - g.radius;
    case PhantomShape::Torus:
      return std::sqrt(square(axial - g.majorRadius) + q[2] * q[2]) - g.radius;
    case PhantomShape::Box: {
      // Rounded box: distance to the inner box shrunk by the rounding, minus it.
      const double inner = g.majorRadius - g.radius;
      const double ax = std::abs(q[0]) - inner, ay = std::abs(q[1]) - inner, az = std::abs(q[2]) - inner;
      const double out = std::sqrt(square(std::max(ax, 0.0)) + square(std::max(ay, 0.0)) + square(std::max(az, 0.0)));
      return out + std::min(std::max({ax, ay, az}), 0.0) - g.radius;
    }
    case PhantomShape::Head:
    case PhantomShape::HeadLabels: break;
  }
  badInput("the head phantom has no analytic surface");
}

std::array<double, 2> principalCurvatures(PhantomShape shape, const AnalyticShape& g,
                                          const Vec3d& w) {
  switch (shape) {
    case PhantomShape::Sphere: return {1.0 / g.radius, 1.0 / g.radius};
    case PhantomShape::Cylinder: return {1.0 / g.radius, 0.0};
    case PhantomShape::Torus: {
      const Vec3d q = w - g.centre;
      const double axial = std::sqrt(q[0] * q[0] + q[1] * q[1]);
      // cos(v): how far the nearest tube point lies towards the outer equator.
      const double ru = axial - g.majorRadius, len = std::sqrt(ru * ru + q[2] * q[2]);
      const double cosV = len > 0.0 ? ru / len : 1.0;
      return {1.0 / g.radius, cosV / (g.majorRadius + g.radius * cosV)};
    }
    case PhantomShape::Box: {
      // How many axes the nearest surface point is rounded along.
      const Vec3d q = w - g.centre;
      const double inner = g.majorRadius - g.radius;
      int rounded = 0;
      for (int a = 0; a < 3; ++a) rounded += std::abs(q[a]) > inner;
      if (rounded <= 1) return {0.0, 0.0};
      return {1.0 / g.radius, rounded == 3 ? 1.0 / g.radius : 0.0};
    }
    case PhantomShape::Head:
    case PhantomShape::HeadLabels: break;
  }
  badInput("the head phantom has no analytic surface");
}

}  // namespace vf
