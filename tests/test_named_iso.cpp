// Iso-values named from the scan's histogram ("otsu", "otsu:K",
// "suggested:N"): parsed and refused in one line, found on a loaded volume
// exactly where `info` finds them whatever the storage type, and one scene
// that draws the outer surface of an int16 MRI, where "50%" finds nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "output/vdb_writer.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/histogram.h"
#include "volume/volume.h"

namespace vf {
namespace {

// An MRI-like head in `type`: an exactly-zero background, a bright scalp, a
// dark skull and the brain, at `scale` times the uint8 values (so an int16
// copy lies far below half its format's range), noise inside the head only.
VoxelData mriLike(int n, ScalarType type, double scale, double offset = 0.0) {
  VoxelData v;
  v.dims = {size_t(n), size_t(n), size_t(n)};
  v.spacing = {1.0, 1.0, 1.0};
  v.type = type;
  v.source = "mri-like";
  v.values.resize(v.voxelCount());
  const double c = 0.5 * (n - 1), R = 0.42 * n;
  const std::vector<std::pair<double, double>> shells = {{R, 170}, {R - 3, 25}, {R - 6, 110}};
  uint64_t state = 99;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        double value = 0;
        for (const auto& [outer, inside] : shells) {
          const double w = std::clamp(outer - r + 0.5, 0.0, 1.0);
          value = value * (1 - w) + inside * w;
        }
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        if (value > 0.5) value = std::max(1.0, value + (double((state >> 11) & 0xff) / 255.0 - 0.5) * 10.0);
        double stored = offset + value * scale;
        if (type != ScalarType::Float32) stored = std::round(stored);
        v.values[(size_t(z) * n + y) * n + x] = float(stored);
      }
  finaliseRanges(v);
  return v;
}

TEST(NamedIso, ParsesTheNamesAndRefusesBadOnesInOneLine) {
  IsoValue a = IsoValue::parse("otsu");
  EXPECT_EQ(a.unit, IsoValue::Unit::Otsu);
  EXPECT_EQ(a.value, 0);
  EXPECT_EQ(a.describe(), "otsu");
  IsoValue b = IsoValue::parse(" OTSU:3 ");
  EXPECT_EQ(b.unit, IsoValue::Unit::Otsu);
  EXPECT_EQ(b.value, 3);
  IsoValue c = IsoValue::parse("suggested:2");
  EXPECT_EQ(c.unit, IsoValue::Unit::Suggested);
  EXPECT_EQ(c.describe(), "suggested:2");
  EXPECT_FALSE(IsoValue::parse("50%").named());
  for (const char* bad : {"otsu:0", "otsu:4", "otsu:", "otsu2", "otsu:1.5"})
    test::expectBadInput([&] { IsoValue::parse(bad); }, {bad, "K = 1..3"});
  for (const char* bad : {"suggested", "suggested:0", "suggested:x", "suggested:-1"})
    test::expectBadInput([&] { IsoValue::parse(bad); }, {bad, "N-th iso-value"});
  test::expectBadInput([] { IsoValue::parse("bone"); }, {"bone", "\"otsu\""});
}

TEST(NamedIso, AVolumeFindsTheValuesInfoPrintsInEveryStorageType) {
  for (const auto& [type, scale, offset] : {std::tuple{ScalarType::UInt8, 1.0, 0.0}, std::tuple{ScalarType::Int16, 4.0, 0.0},
                                            std::tuple{ScalarType::Int16, 3.0, -1024.0},
                                            std::tuple{ScalarType::Float32, 0.01, 0.0}}) {
    SCOPED_TRACE(std::string(scalarName(type)) + " x" + std::to_string(scale));
    VoxelData data = mriLike(40, type, scale, offset);
    const Histogram h = histogramOf(data);
    const std::vector<IsoSuggestion> info = describeIsoSuggestions(h);
    const std::vector<double> otsu = otsuThresholds(h, 3);
    const Volume v(std::move(data));
    const NamedIsoValues& named = v.namedIsoValues();
    ASSERT_EQ(named.suggested.size(), info.size());
    for (size_t k = 0; k < info.size(); ++k) {
      EXPECT_DOUBLE_EQ(named.suggested[k].value, info[k].value) << k;
      EXPECT_EQ(named.suggested[k].separates, info[k].separates);
      const double n = v.checkedIso(IsoValue::parse("suggested:" + std::to_string(k + 1)), "t.toml:3");
      EXPECT_NEAR(v.toRaw(n), info[k].value, 1e-9 * std::abs(v.formatRange()[1] - v.formatRange()[0]));
    }
    ASSERT_EQ(named.otsu.size(), 3u);
    for (size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(named.otsu[k].value, otsu[k]);
    // "otsu" is the boundary of the background and the first tissue: every
    // head voxel's value lies above it and the background below.
    const double first = v.toRaw(v.checkedIso(IsoValue::parse("otsu"), "t.toml:3"));
    EXPECT_GT(first, offset);
    EXPECT_LT(first, offset + 20 * scale);
    const std::string said = v.describeIso(IsoValue::parse("otsu"));
    EXPECT_EQ(said.rfind("otsu = ", 0), 0u) << said;
    EXPECT_NE(said.find("background | first tissue, class 1 | 2 of 4"), std::string::npos) << said;
  }
}

TEST(NamedIso, ANameTheScanDoesNotHaveIsRefusedNamingTheSite) {
  const Volume v(mriLike(32, ScalarType::UInt8, 1.0));
  const size_t count = v.namedIsoValues().suggested.size();
  ASSERT_GE(count, 1u);
  const std::string beyond = "suggested:" + std::to_string(count + 1);
  test::expectBadInput([&] { v.checkedIso(IsoValue::parse(beyond), "scene.toml:7"); },
                       {"scene.toml:7", beyond, "mri-like has " + std::to_string(count) + " suggested iso-values", "info"});
  VoxelData flat;
  flat.dims = {4, 4, 4};
  flat.type = ScalarType::UInt8;
  flat.source = "flat.nrrd";
  flat.values.assign(64, 7.0f);
  finaliseRanges(flat);
  const Volume constant(std::move(flat));
  test::expectBadInput([&] { constant.checkedIso(IsoValue::parse("otsu"), "scene.toml:7"); },
                       {"scene.toml:7", "flat.nrrd has no Otsu thresholds", "all 7"});
}

// The cohort case: an int16 MRI with values up to a few hundred.
// "50%" of the int16 range is raw -0.5, outside the data; "otsu" draws the
// scalp, and the swarm says which value it used.
TEST(NamedIso, OneSceneDrawsAnInt16MriWhereAPercentageFindsNothing) {
  const std::string dir = test::scratchDir();
  writeVdb(mriLike(32, ScalarType::Int16, 4.0), dir + "/mri.vdb");
  auto scene = [&](const std::string& iso) {
    return "seed = 1\n[output]\nfiles = [\"a.svg\"]\n[volume]\nfile = \"" + dir + "/mri.vdb\"\n[[swarm]]\nname = \"skin\"\n[[swarm.script]]\n"
           "type = \"InitIsoBruteforce\"\niso = \"" + iso + "\"\nstep = 0.05\n[swarm.visualiser]\ntype = \"Dots\"\n";
  };
  test::expectBadInput([&] { test::runSceneText(scene("50%")); }, {"test.toml:10", "50%", "outside the data range"});
  test::RanScene ran = test::runSceneText(scene("otsu"));
  const Swarm& s = ran.scene.swarms[0].swarm;
  EXPECT_GT(s.size(), 100u);
  EXPECT_EQ(s.isoName.rfind("otsu = ", 0), 0u) << s.isoName;
  // Every fly is on the scalp, the outer sphere of radius 0.42 n.
  const Vec3d centre = ran.volume().indexToWindow(Vec3d(15.5));
  const double R = ran.volume().voxelInWindow()[0] * 0.42 * 32;
  for (size_t i = 0; i < s.size(); ++i)
    ASSERT_NEAR((Vec3d(s.position[i]) - centre).length(), R, 1.5 * ran.volume().voxelInWindow()[0]) << i;
}

// A CT as scanners store it: int16, -3024 outside the field of view, then
// air, soft tissue and bone, each a narrow mode. Four Otsu classes are one
// too many (the fourth splits the air), and the padding would be a class of
// its own (its boundary with the air is the field-of-view cylinder): "otsu"
// leaves the padding out and takes three classes, so it lies between the
// air and the soft tissue, and info says so.
TEST(NamedIso, OtsuFindsTheSkinOfAPaddedCtWithThreeTissues) {
  VoxelData v;
  const int n = 40;
  v.dims = {size_t(n), size_t(n), size_t(n)};
  v.type = ScalarType::Int16;
  v.source = "ct.nrrd";
  v.values.resize(v.voxelCount());
  const double c = 0.5 * (n - 1);
  uint64_t state = 5;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const double noise = (double((state >> 11) & 0xffff) / 65535.0 - 0.5) * 40.0;
        const double rxy = std::hypot(x - c, y - c), r = std::sqrt(rxy * rxy + (z - c) * (z - c));
        double value = rxy > 0.48 * n ? -3024 : r < 0.2 * n ? 40 + noise : r < 0.25 * n ? 1000 + noise
                                        : r < 0.38 * n ? 40 + noise : -1000 + noise;
        v.values[(size_t(z) * n + y) * n + x] = float(std::round(value));
      }
  finaliseRanges(v);
  const Histogram h = histogramOf(v);
  EXPECT_NEAR(paddingValue(h), -3024, 20);
  const Volume vol(std::move(v));
  const double otsu = vol.toRaw(vol.checkedIso(IsoValue::parse("otsu"), "t.toml:3"));
  EXPECT_GT(otsu, -900);
  EXPECT_LT(otsu, -100);
  EXPECT_NE(vol.describeIso(IsoValue::parse("otsu")).find("of 3"), std::string::npos);
  // Without the padding rule the first suggestion was the padding's
  // boundary with the air, called the skin.
  for (const auto& s : vol.namedIsoValues().suggested) EXPECT_GT(s.value, -1500) << s.separates;
}

}  // namespace
}  // namespace vf
