// A scan's interpolation = "cubic" (docs/scan-smoothing.md): location and
// reprojection place the flies on the Catmull–Rom tricubic of the voxels and
// take their normals from its gradient, on the reference path (CubicField)
// and in the OpenCL kernels (kernels/volume_sampling.cl built with
// -DVF_CUBIC=1); "linear", the default, is the trilinear field unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "compute/opencl.h"
#include "core/session.h"
#include "particles/cell_grid.h"
#include "particles/floaters.h"
#include "particles/quality.h"
#include "particles/random_walk.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "surface/curvature.h"
#include "test_support.h"
#include "volume/phantom.h"

using namespace vf;

namespace {

const char* kSwarm =
    "[[swarm]]\nname = \"s\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = STEP\n"
    "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 25\n[swarm.visualiser]\ntype = \"Dots\"\n";

std::string swarmText(const std::string& step) { return test::replaceOnce(kSwarm, "STEP", step); }

// A scene on a volume handed over in memory; `lines` go into its [volume].
Scene memoryScene(const VoxelData& data, const std::string& lines, const std::string& swarm) {
  Scene s = parseSceneText("[volume]\nfile = \"mem.vdb\"\n" + lines + "\n[output]\nfiles = [\"x.svg\"]\n" + swarm,
                           "mem.toml", "");
  s.volumes[0].provided = std::make_shared<const VoxelData>(data);
  return s;
}

struct Ran {
  Swarm swarm;
  SwarmQuality quality;
};

Ran run(const VoxelData& data, const std::string& lines, const std::string& step, int threads = 2,
        Backend backend = Backend::Reference) {
  Scene scene = memoryScene(data, lines, swarmText(step));
  Session session;
  const SceneVolumes volumes = loadSceneVolumes(session, scene, threads);
  RunOptions opt;
  opt.threads = threads;
  opt.backend = backend;
  runScripts(session, scene, volumes, opt);
  const SwarmSpec& s = scene.swarms.front();
  return {s.swarm, measureSwarm(s.swarm, volumes.of(s), s.swarm.isoNormalised, threads)};
}

bool sameFlies(const Swarm& a, const Swarm& b) {
  return a.size() == b.size() &&
         std::memcmp(a.position.data(), b.position.data(), a.size() * sizeof(Vec3f)) == 0 &&
         std::memcmp(a.normal.data(), b.normal.data(), a.size() * sizeof(Vec3f)) == 0;
}

const VoxelData& sphereData() {
  static const VoxelData d = makePhantom(PhantomShape::Sphere, 40, 1);
  return d;
}

double worstDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double((a[i] - b[i]).length()));
  return worst;
}

}  // namespace

TEST(CubicInterpolation, BadValuesAreRefusedNamingTheKey) {
  const VoxelData& d = sphereData();
  const std::string swarm = swarmText("0.05");
  for (const char* bad : {"interpolation = \"bicubic\"", "interpolation = \"Cubic\"", "interpolation = 3"})
    test::expectBadInput([&] { memoryScene(d, bad, swarm); }, {"mem.toml:3", "interpolation"});
  test::expectBadInput([&] { memoryScene(d, "interpolation = \"spline\"", swarm); }, {"\"linear\" or \"cubic\"", "spline"});
  test::expectBadInput([&] { memoryScene(d, "kind = \"labels\"\ninterpolation = \"cubic\"", swarm); },
                       {"interpolation", "label map"});
}

// "linear" is the default: the same bytes with the key as without it, and
// the surface samplers are the trilinear ones, number for number.
TEST(CubicInterpolation, LinearIsTheDefaultAndUnchanged) {
  const VoxelData& d = sphereData();
  const Ran none = run(d, "", "0.03"), linear = run(d, "interpolation = \"linear\"", "0.03");
  ASSERT_GT(none.swarm.size(), 1000u);
  EXPECT_TRUE(sameFlies(none.swarm, linear.swarm));
  const Ran cubic = run(d, "interpolation = \"cubic\"", "0.03");
  EXPECT_FALSE(sameFlies(none.swarm, cubic.swarm));

  const Volume vol{VoxelData(d)};
  EXPECT_EQ(vol.surfaceInterpolation(), SurfaceInterpolation::Linear);
  for (const Vec3d w : {Vec3d(0.31, 0.52, 0.77), Vec3d(0.5, 0.5, 0.15), Vec3d(0.0, 1.0, 0.4)}) {
    Vec3d g;
    EXPECT_EQ(vol.surfaceSample(w, g), double(vol.value(w)));
    EXPECT_EQ(g, vol.gradient(w));
    EXPECT_EQ(vol.surfaceGradient(w), vol.gradient(w));
    EXPECT_EQ(vol.surfaceValue(w), double(vol.value(w)));
  }
}

// The cubic samplers are CubicField's numbers (value and gradient as
// derivatives() gives them), and the gradient is the value's slope.
TEST(CubicInterpolation, SamplesAreCubicFieldsTricubic) {
  Volume vol{VoxelData(sphereData())};
  vol.setSurfaceInterpolation(SurfaceInterpolation::Cubic);
  const CubicField cubic(vol);
  const double h = 1e-6;
  for (const Vec3d w : {Vec3d(0.31, 0.52, 0.77), Vec3d(0.5, 0.5, 0.15), Vec3d(0.123, 0.456, 0.789)}) {
    const FieldDerivatives f = cubic.derivatives(w);
    Vec3d g;
    EXPECT_EQ(vol.surfaceSample(w, g), f.value);
    EXPECT_EQ(g, f.gradient);
    EXPECT_NEAR(vol.surfaceValue(w), f.value, 1e-12);
    for (int a = 0; a < 3; ++a) {
      Vec3d e(0.0);
      e[a] = h;
      EXPECT_NEAR((vol.surfaceValue(w + e) - vol.surfaceValue(w - e)) / (2 * h), g[a], 1e-5 * (1 + std::abs(g[a])));
    }
  }
  // Interpolating: at a voxel centre it is the voxel's value.
  const Vec3d node = vol.indexToWindow(Vec3d(20, 13, 27));
  EXPECT_NEAR(vol.surfaceValue(node), vol.dense()[20 + 40 * (13 + 40 * 27)], 1e-6);
}

// The flies lie on the Catmull–Rom iso-surface, and no farther from the
// analytic sphere than the linear run's.
TEST(CubicInterpolation, FliesLieOnTheCubicSurface) {
  const VoxelData& d = sphereData();
  const Ran linear = run(d, "", "0.02"), cubic = run(d, "interpolation = \"cubic\"", "0.02");
  ASSERT_GT(cubic.swarm.size(), 2000u);
  Volume vol{VoxelData(d)};
  const CubicField field(vol);
  const double voxel = vol.meanVoxelInWindow(), iso = cubic.swarm.isoNormalised;
  double worst = 0;
  for (const Vec3f& p : cubic.swarm.position) {
    const FieldDerivatives f = field.derivatives(Vec3d(p));
    worst = std::max(worst, std::abs(f.value - iso) / f.gradient.length() / voxel);
  }
  EXPECT_LT(worst, 0.01) << "|f_cubic - iso| / |g|, voxels";
  const AnalyticShape shape = analyticShape(PhantomShape::Sphere, 40);
  auto meanDistance = [&](const Swarm& s) {
    double sum = 0;
    for (const Vec3f& p : s.position) sum += std::abs(analyticSignedDistance(PhantomShape::Sphere, shape, Vec3d(p)));
    return sum / double(s.size()) / voxel;
  };
  const double dl = meanDistance(linear.swarm), dc = meanDistance(cubic.swarm);
  RecordProperty("linear_mean_voxels", std::to_string(dl));
  RecordProperty("cubic_mean_voxels", std::to_string(dc));
  // Measured: 0.0117 voxels linear, 0.0026 cubic (the phantom's ramp is
  // linear in the distance, which the cubic follows between the voxels).
  EXPECT_LE(dc, dl) << "mean distance to the sphere, voxels: linear " << dl << ", cubic " << dc;
  EXPECT_LT(dc, 0.5 * dl) << "mean distance to the sphere, voxels: linear " << dl << ", cubic " << dc;
}

TEST(CubicInterpolation, SameBytesForAnyThreadCount) {
  const VoxelData& d = sphereData();
  EXPECT_TRUE(sameFlies(run(d, "interpolation = \"cubic\"", "0.03", 1).swarm,
                        run(d, "interpolation = \"cubic\"", "0.03", 3).swarm));
}

TEST(CubicInterpolation, OpenCLAgreesWithReference) {
  Session session;
  ComputeDevice* dev = nullptr;
  try {
    dev = acquireDevice(session, Backend::Auto);
  } catch (const Error&) {
  }
  if (!dev) GTEST_SKIP() << "no OpenCL device here";
  Volume vol{VoxelData(sphereData())};
  vol.setSurfaceInterpolation(SurfaceInterpolation::Cubic);
  const Ran located = run(sphereData(), "interpolation = \"cubic\"", "0.03");
  const Swarm& s = located.swarm;
  FloaterSettings fs;
  fs.sigma = std::sqrt(3.0) * 0.03;
  fs.maxStep = 0.25 * fs.sigma;
  fs.iso = 0.5;
  CellGrid grid;
  grid.build(s.position, float(fs.sigma), 2);
  std::vector<Vec3f> pr, nr, pc, nc;
  const auto ref = floatersStepReference(fs, vol, grid, s.position, s.normal, pr, nr, 2);
  const auto ocl = floatersStepOpenCL(*dev, fs, vol, grid, s.position, s.normal, pc, nc);
  ASSERT_EQ(pr.size(), pc.size());
  EXPECT_LT(worstDistance(pr, pc), 1e-3 * vol.meanVoxelInWindow());
  EXPECT_LT(worstDistance(nr, nc), 1e-3);
  EXPECT_NEAR(ocl.meanMotion, ref.meanMotion, 1e-3 * ref.meanMotion);

  RandomWalkSettings rs;
  rs.maxStep = 0.01;
  rs.iso = 0.5;
  rs.seed = 3;
  rs.stream = 11;
  const double mr = randomStepReference(rs, vol, s.position, s.normal, pr, nr, 2);
  const double mc = randomStepOpenCL(*dev, rs, vol, s.position, s.normal, pc, nc);
  EXPECT_LT(worstDistance(pr, pc), 1e-3 * vol.meanVoxelInWindow());
  EXPECT_NEAR(mc, mr, 1e-3 * mr);

  // The same script on both backends ends on the same surface.
  const Ran onDevice = run(sphereData(), "interpolation = \"cubic\"", "0.03", 2, Backend::OpenCL);
  ASSERT_EQ(onDevice.swarm.size(), s.size());
  EXPECT_LT(onDevice.quality.surfaceErrorMax, 0.01);
}

// The oblique 4 x 4 x 5 mm sphere (docs/scan-smoothing.md): the
// normal-angle statistic, linear against cubic, raw and at smooth_mm = 5.
// Measured: the interpolating cubic does NOT make the normals smoother. Its
// analytic gradient weighs the one-voxel differences (1.5 Δ − (m0 + m1)/4 at
// mid-cell) where the trilinear field's central differences average two
// voxels, so it passes more of the partial-volume terraces, the noise and
// the 8-bit quantisation on to the normals (here 9.4° / 21.7° against
// 3.0° / 6.6° raw at step 0.016); smoothing the scan first brings the two
// close (2.46° / 4.11° against 2.32° / 2.85°). The test pins that down.
TEST(CubicInterpolation, NormalAnglesOnTheObliqueAnisotropicSphere) {
  const VoxelData data = makeScanPhantom(PhantomShape::Sphere, {{4.0, 4.0, 5.0}, 20.0}, 1, 2);
  const Ran rawL = run(data, "", "0.016"), rawC = run(data, "interpolation = \"cubic\"", "0.016");
  const Ran smL = run(data, "smooth_mm = 5", "0.016"), smC = run(data, "smooth_mm = 5\ninterpolation = \"cubic\"", "0.016");
  for (const auto* r : {&rawL, &rawC, &smL, &smC}) ASSERT_GT(r->swarm.size(), 1000u);
  auto text = [](const Ran& r) {
    return std::to_string(r.quality.normalAngleMedianDeg) + " / " + std::to_string(r.quality.normalAngleP90Deg);
  };
  RecordProperty("raw_linear", text(rawL));
  RecordProperty("raw_cubic", text(rawC));
  RecordProperty("smooth5_linear", text(smL));
  RecordProperty("smooth5_cubic", text(smC));
  const std::string all = "raw linear " + text(rawL) + ", raw cubic " + text(rawC) + ", smooth_mm 5 linear " +
                          text(smL) + ", smooth_mm 5 cubic " + text(smC);
  // Flies on the cubic surface, in both.
  EXPECT_LT(rawC.quality.surfaceErrorMax, 0.01) << all;
  EXPECT_LT(smC.quality.surfaceErrorMax, 0.01) << all;
  // Smoothing helps the cubic field more than the linear one, to within a
  // quarter of the linear median.
  EXPECT_LT(smC.quality.normalAngleP90Deg, 0.5 * rawC.quality.normalAngleP90Deg) << all;
  EXPECT_LT(smC.quality.normalAngleMedianDeg, 1.25 * smL.quality.normalAngleMedianDeg) << all;
  // The raw cubic normals are rougher than the linear ones (see above); if
  // this ever fails, cubic improved the raw normals: update the docs.
  EXPECT_GT(rawC.quality.normalAngleMedianDeg, rawL.quality.normalAngleMedianDeg) << all;
}
