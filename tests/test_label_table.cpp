// Label maps (docs/labels.md): 3D Slicer .seg.nrrd metadata and layers,
// colour tables beside a NIfTI label map, per-label statistics, the label
// map check, and the `info` listing. tests/make_label_files.py writes the
// files once per run; its docstring gives the boxes the counts below follow.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "volume/label_table.h"
#include "volume/loaders/loaders.h"

using namespace vf;
using vf::test::expectBadInput;

namespace {

bool python3OnPath() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t b = 0; b <= dirs.size();) {
    size_t e = dirs.find(':', b);
    if (e == std::string::npos) e = dirs.size();
    if (e > b && ::access((dirs.substr(b, e - b) + "/python3").c_str(), X_OK) == 0) return true;
    b = e + 1;
  }
  return false;
}

// The generated files' folder, or "" when python3 is absent. Python starts
// slowly here (0.3-0.5 s), so the files are written once per test run.
std::string labelFiles() {
  if (!python3OnPath()) return "";
  const std::string dir =
      (std::filesystem::temp_directory_path() / "vf-tests" / ("LabelFiles-" + std::to_string(::getpid()))).string();
  if (std::filesystem::exists(dir + "/bad.ctbl")) return dir;
  const std::string make = "python3 -S " + std::string(VF_SOURCE_DIR) + "/tests/make_label_files.py " + dir;
  EXPECT_EQ(std::system(make.c_str()), 0) << make;
  return dir;
}

#define VF_REQUIRE_LABEL_FILES(dir)       \
  const std::string dir = labelFiles(); \
  if (dir.empty()) GTEST_SKIP() << "python3 not found: tests/make_label_files.py cannot write the label files"

void expectVec(const Vec3d& v, const Vec3d& want) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(v[a], want[a], 1e-9) << "axis " << a;
}

const LabelStats* statsOf(const std::vector<LabelStats>& s, int64_t value) {
  for (const auto& x : s)
    if (x.value == value) return &x;
  return nullptr;
}

VoxelData smallVolume(std::vector<float> values, size_t nx) {
  VoxelData v;
  v.dims = {nx, 1, 1};
  v.values = std::move(values);
  v.source = "mem";
  return v;
}

}  // namespace

TEST(LabelSegNrrd, MetadataNamesColoursAndValues) {
  VF_REQUIRE_LABEL_FILES(dir);
  const std::string path = dir + "/seg.seg.nrrd";
  VoxelData v = loadVoxelData(path);
  EXPECT_EQ(v.metadata.at("Segment0_Name"), "liver");
  EXPECT_EQ(v.metadata.at("Segmentation_MasterRepresentation"), "Binary labelmap");
  EXPECT_EQ(v.metadata.at("Note"), "two\nlines and a \\ backslash");
  ASSERT_TRUE(hasSegmentMetadata(v.metadata));
  LabelTable t = labelTableFromMetadata(v.metadata, path);
  ASSERT_EQ(t.labels.size(), 3u);
  EXPECT_EQ(t.labels[2].name, "kidney");
  EXPECT_EQ(t.labels[2].value, 5);
  ASSERT_NE(t.byValue(2), nullptr);
  EXPECT_EQ(t.byValue(2)->name, "spleen");
  EXPECT_EQ(t.byValue(3), nullptr);
  EXPECT_EQ(t.byValue(1, 1), nullptr);
  ASSERT_NE(t.byName("Liver"), nullptr);
  EXPECT_EQ(t.byName("Liver")->value, 1);
  EXPECT_EQ(t.byName("pancreas"), nullptr);
  EXPECT_TRUE(t.labels[0].hasColour);
  EXPECT_NEAR(t.labels[0].colour.r, 0.866667, 1e-9);
  EXPECT_NEAR(t.labels[0].colour.b, 0.396078, 1e-9);
  EXPECT_EQ(t.knownNames(), "liver, spleen, kidney");
}

TEST(LabelSegNrrd, StatisticsGiveVoxelsMillilitresAndLpsBoxes) {
  VF_REQUIRE_LABEL_FILES(dir);
  VoxelData v = loadVoxelData(dir + "/seg.seg.nrrd");
  auto s = labelStatistics(v, v.source);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].value, 0);
  EXPECT_EQ(s[0].voxels, 24u * 24 * 24 - 512 - 240 - 216);
  const LabelStats* liver = statsOf(s, 1);
  ASSERT_NE(liver, nullptr);
  EXPECT_EQ(liver->voxels, 512u);
  EXPECT_NEAR(liver->millilitres, 512 * 3.375 / 1000, 1e-9);
  expectVec(liver->lo, {-7, 24.5, 36});
  expectVec(liver->hi, {3.5, 35, 46.5});
  EXPECT_EQ(statsOf(s, 2)->voxels, 240u);
  EXPECT_EQ(statsOf(s, 5)->voxels, 216u);
  expectVec(statsOf(s, 5)->lo, {-10 + 21, 20 + 21, 30 + 21});
}

TEST(LabelSegNrrd, LayeredSegmentationNeedsALayerChosen) {
  VF_REQUIRE_LABEL_FILES(dir);
  const std::string path = dir + "/layers.seg.nrrd";
  expectBadInput([&] { loadVoxelData(path); },
                 {"layers.seg.nrrd", "a layered segmentation with 2 layers: choose one with layer = 0..1"});
  LoadOptions o;
  o.layer = 2;
  expectBadInput([&] { loadVoxelData(path, o); }, {"layers.seg.nrrd", "layer 2 is out of range", "0..1"});
  o.layer = 0;
  auto s0 = labelStatistics(loadVoxelData(path, o), path);
  ASSERT_EQ(s0.size(), 2u);
  EXPECT_EQ(statsOf(s0, 1)->voxels, 256u);
  o.layer = 1;
  VoxelData v1 = loadVoxelData(path, o);
  EXPECT_EQ(v1.dims, (std::array<size_t, 3>{8, 8, 8}));
  auto s1 = labelStatistics(v1, path);
  ASSERT_EQ(s1.size(), 3u);
  EXPECT_EQ(statsOf(s1, 1)->voxels, 64u);
  EXPECT_EQ(statsOf(s1, 2)->voxels, 32u);
  LabelTable t = labelTableFromMetadata(v1.metadata, path);
  EXPECT_EQ(t.byValue(1, 1)->name, "vessel");
  EXPECT_EQ(t.byValue(1, 0)->name, "bone");
}

TEST(LabelNifti, ColourTablesAndStatistics) {
  VF_REQUIRE_LABEL_FILES(dir);
  for (const char* name : {"labels.nii", "labels-float.nii"}) {
    SCOPED_TRACE(name);
    VoxelData v = loadVoxelData(dir + "/" + name);
    EXPECT_TRUE(v.metadata.empty());
    checkLabelData(v, v.source);
    auto s = labelStatistics(v, v.source);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(statsOf(s, 1)->voxels, 48u);
    EXPECT_NEAR(statsOf(s, 1)->millilitres, 48 * 12 / 1000.0, 1e-9);
    // RAS x = 2i-10, y = 2j-20 flip sign in LPS; z = 3k+5.
    expectVec(statsOf(s, 1)->lo, {2, 10, 5});
    expectVec(statsOf(s, 1)->hi, {8, 16, 11});
    EXPECT_EQ(statsOf(s, 3)->voxels, 480u);
    EXPECT_EQ(statsOf(s, 0)->voxels, 16u * 12 * 10 - 48 - 480);
  }
  LabelTable slicer = readLabelTableFile(dir + "/labels.ctbl", {});
  ASSERT_EQ(slicer.labels.size(), 4u);
  EXPECT_EQ(slicer.byValue(3)->name, "kidney_left");
  EXPECT_NEAR(slicer.byValue(1)->colour.r, 221 / 255.0, 1e-12);
  EXPECT_NEAR(slicer.byValue(0)->colour.a, 0.0, 1e-12);
  EXPECT_EQ(slicer.byName("SPLEEN")->value, 2);
  LabelTable snap = readLabelTableFile(dir + "/labels-itksnap.txt", {});
  ASSERT_EQ(snap.labels.size(), 3u);
  EXPECT_EQ(snap.byValue(0)->name, "Clear Label");
  EXPECT_EQ(snap.byValue(3)->name, "Right kidney");
  EXPECT_NEAR(snap.byValue(3)->colour.g, 1.0, 1e-12);
  EXPECT_NEAR(snap.byValue(3)->colour.a, 0.5, 1e-12);
}

TEST(LabelTableFile, MalformedLinesNameFileAndLine) {
  VF_REQUIRE_LABEL_FILES(dir);
  expectBadInput([&] { readLabelTableFile(dir + "/bad.ctbl", {}); }, {"bad.ctbl:4:", "3D Slicer colour table"});
  const std::string path = vf::test::scratchDir() + "/t.txt";
  auto bad = [&](const std::string& text, const std::vector<std::string>& want) {
    vf::test::writeText(path, text);
    expectBadInput([&] { readLabelTableFile(path, {}); }, want);
  };
  bad("1 a 1 2 3 4\n# c\n1 b 1 2 3 4\n", {"t.txt:3:", "value 1 is given twice (first on line 1)"});
  bad("1 a 300 2 3 4\n", {"t.txt:1:", "red \"300\""});
  bad("x a 1 2 3 4\n", {"t.txt:1:", "value \"x\""});
  bad("  1 255 0 0 1 1 1 \"a\"\n  2 255 0 0 1.5 1 1 \"b\"\n", {"t.txt:2:", "alpha \"1.5\""});
  bad("  1 255 0 0 1 1 \"a\"\n", {"t.txt:1:", "7 numbers"});
  bad("# nothing\n", {"t.txt", "no labels"});
  expectBadInput([&] { labelTableFromMetadata({{"Segment0_Color", "1 0"}}, "s.seg.nrrd"); },
                 {"s.seg.nrrd", "Segment0_Color"});
  expectBadInput([&] { labelTableFromMetadata({{"Segment0_LabelValue", "one"}}, "s.seg.nrrd"); },
                 {"s.seg.nrrd", "Segment0_LabelValue \"one\""});
}

TEST(LabelData, FloatSamplesMustBeWholeNumbers) {
  VoxelData v = smallVolume({0, 1, 1, 2.5f}, 4);
  expectBadInput([&] { checkLabelData(v, "scan.nii"); },
                 {"scan.nii", "not a label map", "float32 sample 2.5 at voxel (3, 0, 0)"});
  v.values[3] = NAN;
  expectBadInput([&] { checkLabelData(v, "scan.nii"); }, {"scan.nii", "not a label map"});
  v.values[3] = 7;
  checkLabelData(v, "scan.nii");
  auto s = labelStatistics(v, "scan.nii");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[1].voxels, 2u);
  expectVec(s[1].lo, {1, 0, 0});
  expectVec(s[1].hi, {2, 0, 0});
}

TEST(LabelData, MoreThan65536DistinctValuesIsNotALabelMap) {
  std::vector<float> values(65537);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i);
  VoxelData v = smallVolume(values, values.size());
  expectBadInput([&] { checkLabelData(v, "[volume] file"); }, {"[volume] file", "more than 65536 distinct values"});
  v.values.back() = 0;
  EXPECT_EQ(labelStatistics(v, "x").size(), 65536u);
}

TEST(LabelNrrd, KeyValueLimits) {
  const std::string dir = vf::test::scratchDir();
  const std::string head = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n";
  vf::test::writeText(dir + "/big.nrrd", head + "k:=" + std::string((1 << 20) + 1, 'x') + "\n\n\x01");
  expectBadInput([&] { loadVoxelData(dir + "/big.nrrd"); }, {"big.nrrd: line 6", "over 1 MiB"});
  std::string many = head;
  for (int i = 0; i <= 100000; ++i) many += "k" + std::to_string(i) + ":=1\n";
  vf::test::writeText(dir + "/many.nrrd", many + "\n\x01");
  expectBadInput([&] { loadVoxelData(dir + "/many.nrrd"); }, {"many.nrrd: line 100006", "more than 100000"});
}

TEST(LabelCli, InfoListsTheSegments) {
  VF_REQUIRE_LABEL_FILES(dir);
  auto r = vf::test::runCli("info --quiet --json " + dir + "/seg.seg.nrrd");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const auto& labels = j.at("labels");
  ASSERT_EQ(labels.size(), 4u);
  EXPECT_EQ(labels[0]["name"], "(background)");
  EXPECT_EQ(labels[1]["value"], 1);
  EXPECT_EQ(labels[1]["name"], "liver");
  EXPECT_EQ(labels[1]["colour"], "#dd8265");
  EXPECT_EQ(labels[1]["voxels"], 512);
  EXPECT_NEAR(labels[1]["millilitres"].get<double>(), 1.728, 1e-9);
  EXPECT_EQ(labels[1]["bbox_mm"]["lo"], nlohmann::json::array({-7.0, 24.5, 36.0}));
  EXPECT_EQ(labels[1]["bbox_mm"]["hi"], nlohmann::json::array({3.5, 35.0, 46.5}));
  EXPECT_EQ(labels[3]["name"], "kidney");
  EXPECT_EQ(labels[3]["value"], 5);

  r = vf::test::runCli("info --quiet --labels-file " + dir + "/labels.ctbl " + dir + "/labels.nii");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("kidney_left"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spleen"), std::string::npos) << "named labels absent from the volume are listed";

  r = vf::test::runCli("info --quiet " + dir + "/layers.seg.nrrd");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("choose one with layer = 0..1"), std::string::npos) << r.err;
  r = vf::test::runCli("info --quiet --json --layer 1 " + dir + "/layers.seg.nrrd");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("labels")[1]["name"], "vessel");

  r = vf::test::runCli("info --quiet --labels-file " + dir + "/bad.ctbl " + dir + "/labels.nii");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.ctbl:4:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}
