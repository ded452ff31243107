// A scan volume's smooth_mm (docs/scan-smoothing.md): a Gaussian in patient
// mm, the same width along every axis whatever the voxel shape, replacing
// the scan's values for everything downstream; the normal-angle statistic
// of `stats`; the oblique, anisotropic scan phantom; info's suggestion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/session.h"
#include "particles/quality.h"
#include "scene/runner.h"
#include "test_support.h"
#include "volume/phantom.h"
#include "volume/scan_smoothing.h"

namespace fs = std::filesystem;
using namespace vf;

namespace {

// A scene on a volume handed over in memory (spec.provided), `smooth` the
// [volume] line(s) about smoothing.
Scene memoryScene(const VoxelData& data, const std::string& smooth, const std::string& swarm = "") {
  std::string text = "[volume]\nfile = \"mem.vdb\"\n" + smooth + "\n[output]\nfiles = [\"x.svg\"]\n";
  text += swarm.empty() ? "[[swarm]]\nname = \"s\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n"
                          "step = 0.05\n[swarm.visualiser]\ntype = \"Dots\"\n"
                        : swarm;
  Scene s = parseSceneText(text, "mem.toml", "");
  s.volumes[0].provided = std::make_shared<const VoxelData>(data);
  return s;
}

// A point of 1000 at the centre of an anisotropic grid (1 x 1 x 3 mm).
VoxelData impulse() {
  VoxelData d;
  d.dims = {41, 41, 15};
  d.spacing = {1.0, 1.0, 3.0};
  d.type = ScalarType::Float32;
  d.formatRange = {0.0, 1000.0};
  d.values.assign(d.voxelCount(), 0.0f);
  d.values[20 + 41 * (20 + 41 * 7)] = 1000.0f;
  d.source = "impulse";
  return d;
}

// Standard deviation in mm of the mass along axis `a` through the centre.
double widthMm(const VoxelData& d, int a) {
  double m = 0, m2 = 0;
  const std::array<size_t, 3> c{20, 20, 7};
  for (size_t k = 0; k < d.dims[2]; ++k)
    for (size_t j = 0; j < d.dims[1]; ++j)
      for (size_t i = 0; i < d.dims[0]; ++i) {
        const double v = d.values[i + d.dims[0] * (j + d.dims[1] * k)];
        const std::array<size_t, 3> ijk{i, j, k};
        const double x = (double(ijk[size_t(a)]) - double(c[size_t(a)])) * d.spacing[a];
        m += v;
        m2 += v * x * x;
      }
  return std::sqrt(m2 / m);
}

// The sphere on a 4 x 4 x 5 mm grid tilted 20 degrees: located and spread by
// 25 DistributeFloaters steps on the reference path.
SwarmQuality sphereAngles(const VoxelData& data, double smoothMm) {
  const std::string swarm =
      "[[swarm]]\nname = \"ball\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.016\n"
      "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 25\n[swarm.visualiser]\ntype = \"Dots\"\n";
  Scene scene = memoryScene(data, "smooth_mm = " + std::to_string(smoothMm), swarm);
  Session session;
  const SceneVolumes volumes = loadSceneVolumes(session, scene, 2);
  RunOptions opt;
  opt.threads = 2;
  opt.backend = Backend::Reference;
  runScripts(session, scene, volumes, opt);
  const SwarmSpec& s = scene.swarms.front();
  return measureSwarm(s.swarm, volumes.of(s), s.swarm.isoNormalised, 2);
}

}  // namespace

TEST(ScanSmoothing, ZeroLeavesTheValuesByteIdentical) {
  const VoxelData raw = makePhantom(PhantomShape::Sphere, 24, 1);
  VoxelData copy = raw;
  const ScanSmoothing none = smoothScan(copy, 0.0, {}, "here");
  EXPECT_EQ(none.sigmaVoxels[0], 0.0);
  ASSERT_EQ(copy.values.size(), raw.values.size());
  EXPECT_EQ(std::memcmp(copy.values.data(), raw.values.data(), raw.values.size() * sizeof(float)), 0);
  EXPECT_EQ(copy.source, raw.source);

  // Through a scene: smooth_mm = 0 and no smooth_mm load the same bytes.
  Session session;
  const SceneVolumes a = loadSceneVolumes(session, memoryScene(raw, ""), 2);
  const SceneVolumes b = loadSceneVolumes(session, memoryScene(raw, "smooth_mm = 0"), 2);
  ASSERT_EQ(a.frame().dense().size(), b.frame().dense().size());
  EXPECT_EQ(std::memcmp(a.frame().dense().data(), b.frame().dense().data(), a.frame().dense().size() * sizeof(float)), 0);
  // And smoothing changes them, keeping the normalisation.
  const SceneVolumes c = loadSceneVolumes(session, memoryScene(raw, "smooth_mm = 1.5"), 2);
  EXPECT_NE(std::memcmp(a.frame().dense().data(), c.frame().dense().data(), a.frame().dense().size() * sizeof(float)), 0);
  EXPECT_EQ(c.frame().formatRange()[0], a.frame().formatRange()[0]);
  EXPECT_EQ(c.frame().formatRange()[1], a.frame().formatRange()[1]);
  EXPECT_GE(c.frame().rawRange()[0], a.frame().rawRange()[0]);
  EXPECT_LE(c.frame().rawRange()[1], a.frame().rawRange()[1]);
}

TEST(ScanSmoothing, IsIsotropicInMillimetres) {
  VoxelData d = impulse();
  const ScanSmoothing s = smoothScan(d, 3.0, {}, "impulse");
  EXPECT_DOUBLE_EQ(s.sigmaVoxels[0], 3.0);
  EXPECT_DOUBLE_EQ(s.sigmaVoxels[2], 1.0);
  // The blurred point is as wide in mm along x (1 mm voxels) as along z
  // (3 mm voxels): both σ = 3 mm.
  EXPECT_NEAR(widthMm(d, 0), 3.0, 0.05);
  EXPECT_NEAR(widthMm(d, 1), 3.0, 0.05);
  EXPECT_NEAR(widthMm(d, 2), 3.0, 0.05);
  // Mass is kept, and the float file's normalisation is the raw one.
  double sum = 0;
  for (float v : d.values) sum += v;
  EXPECT_NEAR(sum, 1000.0, 0.1);
  EXPECT_EQ(d.formatRange[1], 1000.0);
}

TEST(ScanSmoothing, FloatFilesKeepTheirRawNormalisation) {
  VoxelData d = impulse();
  d.formatRange = {0.0, 0.0};  // a loader that leaves it to finaliseRanges
  smoothScan(d, 2.0, {}, "impulse");
  EXPECT_EQ(d.formatRange[0], 0.0);
  EXPECT_EQ(d.formatRange[1], 1000.0);  // the raw peak, not the blurred one
}

TEST(ScanSmoothing, DoesNotDependOnThreads) {
  const VoxelData raw = makeScanPhantom(PhantomShape::Sphere, {{6.0, 6.0, 8.0}, 15.0}, 1, 1);
  VoxelData one = raw, two = raw;
  smoothScan(one, 5.0, {}, "x", 1);
  smoothScan(two, 5.0, {}, "x", 3);
  EXPECT_EQ(std::memcmp(one.values.data(), two.values.data(), one.values.size() * sizeof(float)), 0);
  const VoxelData again = makeScanPhantom(PhantomShape::Sphere, {{6.0, 6.0, 8.0}, 15.0}, 1, 3);
  EXPECT_EQ(std::memcmp(raw.values.data(), again.values.data(), raw.values.size() * sizeof(float)), 0);
}

TEST(ScanSmoothing, BadValuesAreRefusedNamingTheKey) {
  const VoxelData raw = makePhantom(PhantomShape::Sphere, 16, 1);
  for (const char* bad : {"smooth_mm = -1", "smooth_mm = nan", "smooth_mm = inf", "smooth_mm = \"5\""})
    test::expectBadInput([&] { memoryScene(raw, bad); }, {"mem.toml:3", "smooth_mm"});
  test::expectBadInput([&] { memoryScene(raw, "kind = \"labels\"\nsmooth_mm = 2"); }, {"smooth_mm", "label map"});
  test::expectBadInput([&] { memoryScene(raw, "smooth = 2"); }, {"'smooth'", "smooth_mm"});
  VoxelData d = impulse();
  test::expectBadInput([&] { smoothScan(d, -0.5, {}, "vol"); }, {"vol", "smooth_mm"});
  // Memory goes through --max-memory.
  ResourceLimits tight;
  tight.maxMemory = 1000;
  test::expectBadInput([&] { smoothScan(d, 1.0, tight, "vol"); }, {"vol", "smooth_mm", "--max-memory"});
}

TEST(ScanSmoothing, ObliqueAnisotropicPhantomHasItsGrid) {
  const VoxelData d = makeScanPhantom(PhantomShape::Sphere, {{4.0, 4.0, 5.0}, 20.0}, 1, 2);
  EXPECT_EQ(d.spacing[2], 5.0);
  EXPECT_NEAR(d.direction[2][2], std::cos(20.0 * M_PI / 180.0), 1e-12);  // tilted: z is not an index axis
  EXPECT_GT(std::abs(d.direction[1][2]), 0.3);
  // The 168 mm ball is in the box, with background around it.
  EXPECT_GT(double(d.dims[2]) * 5.0, 168.0);
  EXPECT_EQ(d.values.front(), 0.0f);
  test::expectBadInput([] { makeScanPhantom(PhantomShape::Torus, {}, 1); }, {"head or a sphere"});
  test::expectBadInput([] { makeScanPhantom(PhantomShape::Sphere, {{0.1, 1.0, 1.0}, 0.0}, 1); }, {"spacing"});
}

TEST(ScanSmoothing, SmoothedScanHasSmootherNormals) {
  const VoxelData data = makeScanPhantom(PhantomShape::Sphere, {{4.0, 4.0, 5.0}, 20.0}, 1, 2);
  const SwarmQuality raw = sphereAngles(data, 0.0);
  const SwarmQuality smooth = sphereAngles(data, 5.0);
  RecordProperty("raw_median", std::to_string(raw.normalAngleMedianDeg));
  RecordProperty("smooth_median", std::to_string(smooth.normalAngleMedianDeg));
  ASSERT_GT(raw.particles, 1000u);
  ASSERT_GT(smooth.particles, 1000u);
  EXPECT_GT(raw.normalAngleMedianDeg, 0.0);
  EXPECT_LT(smooth.normalAngleMedianDeg, raw.normalAngleMedianDeg);
  EXPECT_LT(smooth.normalAngleP90Deg, 0.8 * raw.normalAngleP90Deg)
      << "raw " << raw.normalAngleMedianDeg << " / " << raw.normalAngleP90Deg << ", smoothed "
      << smooth.normalAngleMedianDeg << " / " << smooth.normalAngleP90Deg;
}

TEST(ScanSmoothing, NormalAnglesOfKnownPoints) {
  // A flat patch: every neighbour's normal is the same, 0°; tilting every
  // other row's normals by 10° gives 10° to a row neighbour.
  std::vector<Vec3f> p, n;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      p.emplace_back(0.01f * float(i), 0.01f * float(j), 0.0f);
      n.emplace_back(0.0f, 0.0f, 1.0f);
    }
  SwarmQuality flat = measurePoints(p, n, 0.05, 2);
  EXPECT_NEAR(flat.normalAngleMedianDeg, 0.0, 1e-3);
  EXPECT_NEAR(flat.normalAngleP90Deg, 0.0, 1e-3);
  const float c = float(std::cos(10.0 * M_PI / 180.0)), s = float(std::sin(10.0 * M_PI / 180.0));
  for (size_t k = 0; k < n.size(); ++k)
    if ((k / 20) % 2) n[k] = Vec3f(0.0f, s, c);
  SwarmQuality rows = measurePoints(p, n, 0.05, 2);
  EXPECT_NEAR(rows.normalAngleP90Deg, 10.0, 0.01);
  EXPECT_EQ(measurePoints(p, {}, 0.05, 2).normalAngleMedianDeg, 0.0);  // no normals
}

TEST(ScanSmoothing, InfoSuggestsSmoothingForThickSlices) {
  const SmoothingSuggestion lidc = suggestScanSmoothing({1.4, 1.4, 2.5});
  EXPECT_NEAR(lidc.anisotropy, 2.5 / 1.4, 1e-12);
  EXPECT_EQ(lidc.smoothMm, 2.5);
  EXPECT_EQ(lidc.sliceAxis, 2);
  EXPECT_NE(describeSmoothingSuggestion(lidc, {1.4, 1.4, 2.5}).find("smooth_mm = 2.5"), std::string::npos);
  EXPECT_EQ(suggestScanSmoothing({4.0, 4.0, 5.0}).smoothMm, 5.0);  // the MRI, 1.25x
  EXPECT_EQ(suggestScanSmoothing({1.0, 1.0, 1.15}).smoothMm, 0.0);
  EXPECT_EQ(describeSmoothingSuggestion(suggestScanSmoothing({1, 1, 1}), {1, 1, 1}), "");
  EXPECT_EQ(suggestScanSmoothing({3.0, 0.9, 0.9}).sliceAxis, 0);

  // The command, on a 6 x 6 x 10 mm sphere phantom written and read back.
  const fs::path dir = fs::path(test::scratchDir()) / "scan-smoothing";
  fs::create_directories(dir);
  const std::string file = (dir / "thick.vdb").string();
  const auto made = test::runCli("phantom --shape sphere --spacing 6,6,10 --oblique 10 -o " + file);
  ASSERT_EQ(made.code, 0) << made.err;
  const auto text = test::runCli("info " + file);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("suggest smooth_mm = 10"), std::string::npos) << text.out;
  const auto json = test::runCli("info --json " + file);
  ASSERT_EQ(json.code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["suggested_smooth_mm"].get<double>(), 10.0);
  EXPECT_NEAR(j["anisotropy"].get<double>(), 10.0 / 6.0, 1e-9);
  EXPECT_EQ(test::runCli("phantom --shape sphere --spacing 6,6 -o " + file).code, 2);
}

TEST(ScanSmoothing, StatsReportsNormalAnglesOnASmoothedScene) {
  const fs::path dir = fs::path(test::scratchDir()) / "scan-smoothing";
  fs::create_directories(dir);
  const std::string scene = (dir / "ball.toml").string();
  auto text_of = [](const std::string& smooth) {
    return "[volume]\nphantom = \"sphere\"\nsize = 32\nsmooth_mm = " + smooth + "\n[output]\nfiles = [\"b.svg\"]\n"
           "[[swarm]]\nname = \"ball\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n"
           "step = 0.04\n[swarm.visualiser]\ntype = \"Dots\"\n";
  };
  test::writeText(scene, text_of("1.5"));
  const auto json = test::runCli("stats --json --backend reference " + scene);
  ASSERT_EQ(json.code, 0) << json.err;
  const auto rows = nlohmann::json::parse(json.out);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_GT(rows[0]["normal_angle_median_deg"].get<double>(), 0.0);
  EXPECT_GE(rows[0]["normal_angle_p90_deg"].get<double>(), rows[0]["normal_angle_median_deg"].get<double>());
  const auto text = test::runCli("stats --backend reference " + scene);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("nang_med"), std::string::npos) << text.out;
  EXPECT_NE(text.err.find("smoothed: sigma 1.5 x 1.5 x 1.5 voxels"), std::string::npos) << text.err;
  test::writeText(scene, text_of("-2"));
  const auto bad = test::runCli("stats " + scene);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("ball.toml:4"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("smooth_mm"), std::string::npos) << bad.err;
}
