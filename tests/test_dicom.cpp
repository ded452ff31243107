// DICOM loader tests: the chest CT (LIDC2.mha) written with GDCM as series
// in every lossless transfer syntax, mixed in one folder with a second
// series and a report, must come back with the MetaImage's values, grid and
// orientation and give the same flies; malformed stacks are refused; the
// real files pydicom ships (MR_small in seven encodings, CT_small, a
// multi-frame RT dose, a DICOMDIR tree) load.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/file_io.h"
#include "dicom_fixture.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/loaders/dicom.h"
#include "volume/loaders/loaders.h"

namespace fs = std::filesystem;
using namespace vf;
using vf::test::DicomSeriesSpec;
using vf::test::DicomSliceHeader;
using vf::test::DicomSyntax;
using vf::test::expectBadInput;

namespace {

const std::string kUidA = "1.2.826.0.1.3680043.10.1011.11";
const std::string kUidB = "1.2.826.0.1.3680043.10.1011.12";
const std::string kUidReport = "1.2.826.0.1.3680043.10.1011.13";

// What `volumeflies info --quiet ARGS` prints, stderr included; `code` is
// its exit status.
std::string infoOutput(const std::string& args, int& code) {
  const std::string cmd = std::string(VF_BINARY) + " info --quiet " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  code = WEXITSTATUS(pclose(p));
  return out;
}

LoadOptions seriesOption(const std::string& series) {
  LoadOptions o;
  o.series = series;
  return o;
}

// Per process: ctest runs each test in its own process, several at once.
std::string suiteDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "vf-tests" / ("dicom-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void expectSameGrid(const VoxelData& a, const VoxelData& b) {
  ASSERT_EQ(a.dims, b.dims);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.spacing[i], b.spacing[i], 1e-9 * b.spacing[i]) << "spacing " << i;
    EXPECT_NEAR(a.origin[i], b.origin[i], 1e-6) << "origin " << i;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a.direction(i, j), b.direction(i, j), 1e-9) << "direction " << i << j;
  }
  EXPECT_EQ(a.space, b.space);
}

void expectSameValues(const VoxelData& a, const VoxelData& b) {
  ASSERT_EQ(a.values.size(), b.values.size());
  size_t differ = 0, first = 0;
  for (size_t i = 0; i < a.values.size(); ++i)
    if (a.values[i] != b.values[i] && differ++ == 0) first = i;
  EXPECT_EQ(differ, 0u) << "first difference at voxel " << first << ": " << a.values[first] << " vs "
                        << b.values[first];
}

// The chest CT written twice into one folder: series A as 8-bit samples
// (the MetaImage's own type) uncompressed, series B as CT scanners write
// it, signed 12-bit with a rescale, JPEG-LS compressed, in a subfolder; plus
// a report and a text file the loader must step over.
class DicomLidc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string mha = test::sharedData("LIDC2.mha");
    if (mha.empty()) return;
    mha_ = new VoxelData(loadVoxelData(mha));
    root_ = suiteDir("lidc");
    folder_ = root_ + "/mixed";
    DicomSeriesSpec a;
    a.dir = folder_;
    a.seriesUid = kUidA;
    a.seriesNumber = 1;
    a.description = "LIDC2 8-bit";
    a.bitsAllocated = a.bitsStored = 8;
    a.seed = 11;
    test::writeDicomSeries(*mha_, a);
    DicomSeriesSpec b;
    b.dir = folder_ + "/sub";
    b.seriesUid = kUidB;
    b.seriesNumber = 2;
    b.description = "LIDC2 12-bit JPEG-LS";
    b.syntax = DicomSyntax::JpegLs;
    b.bitsStored = 12;
    b.isSigned = true;
    b.slope = 0.25;  // stored = 4 HU - 1000
    b.intercept = 250;
    b.seed = 12;
    test::writeDicomSeries(*mha_, b);
    test::writeDicomReport(folder_ + "/report", kUidReport, 3);
    test::writeText(folder_ + "/README.txt", "not DICOM\n");
  }
  static void TearDownTestSuite() {
    delete mha_;
    mha_ = nullptr;
    if (!root_.empty()) fs::remove_all(root_);
  }
  void SetUp() override {
    if (!mha_) GTEST_SKIP() << "real scan LIDC2.mha not found in " << VF_SHARED_DATA << " (shared data folder absent)";
  }
  static VoxelData* mha_;
  static std::string root_, folder_;
};
VoxelData* DicomLidc::mha_ = nullptr;
std::string DicomLidc::root_, DicomLidc::folder_;

TEST_F(DicomLidc, ListsTheSeriesOfAMixedFolder) {
  const DicomListing l = listDicomSeries(folder_, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 3u);
  EXPECT_EQ(l.nonDicomFiles, 1u);
  EXPECT_EQ(l.series[0].uid, kUidA);
  EXPECT_EQ(l.series[0].modality, "CT");
  EXPECT_EQ(l.series[0].description, "LIDC2 8-bit");
  EXPECT_EQ(l.series[0].files, 133u);
  EXPECT_EQ(l.series[0].dims, (std::array<size_t, 3>{256, 256, 133}));
  EXPECT_TRUE(l.series[0].volume);
  EXPECT_EQ(l.series[1].uid, kUidB);
  EXPECT_EQ(l.series[1].syntaxes, std::vector<std::string>{"JPEG-LS lossless"});
  EXPECT_TRUE(l.series[1].volume);
  EXPECT_EQ(l.series[2].modality, "SR");
  EXPECT_FALSE(l.series[2].volume);
  EXPECT_NE(l.series[2].note.find("not an image"), std::string::npos) << l.series[2].note;
}

TEST_F(DicomLidc, InfoListsTheSeries) {
  int code = -1;
  const std::string out = infoOutput(folder_, code);
  // Two volume series and none chosen: the listing is the answer.
  EXPECT_EQ(code, 0) << out;
  for (const std::string& s : {kUidA, kUidB, std::string("LIDC2 12-bit JPEG-LS"), std::string("256 x 256 x 133"),
                               std::string("3) " + kUidReport + " SR"), std::string("--series")})
    EXPECT_NE(out.find(s), std::string::npos) << "lacks " << s << ":\n" << out;
  EXPECT_EQ(out.find("histogram"), std::string::npos) << out;
}

TEST_F(DicomLidc, InfoListSeriesJsonNamesEachSeriesForScripts) {
  int code = -1;
  const std::string out = infoOutput("--list-series --json " + folder_, code);
  ASSERT_EQ(code, 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["series"].size(), 3u) << out;
  EXPECT_EQ(j["series"][0]["index"], 1);
  EXPECT_EQ(j["series"][0]["uid"], kUidA);
  EXPECT_EQ(j["series"][1]["dims"], nlohmann::json({256, 256, 133}));
  EXPECT_TRUE(j["series"][1]["volume"].get<bool>());
  EXPECT_FALSE(j["series"][2]["volume"].get<bool>());
  EXPECT_EQ(j["series"][2]["modality"], "SR");
  const std::string refused = infoOutput("--list-series " + test::sharedData("LIDC2.mha"), code);
  EXPECT_EQ(code, 2) << refused;
  EXPECT_NE(refused.find("--list-series: not a DICOM folder or file"), std::string::npos) << refused;
}

TEST_F(DicomLidc, InfoWithASeriesDescribesItsVolume) {
  int code = -1;
  const std::string out = infoOutput("--series 2 " + folder_, code);
  EXPECT_EQ(code, 0) << out;
  for (const char* s : {"256 x 256 x 133", "int16 (normalised over -262..761.75)", "histogram"})
    EXPECT_NE(out.find(s), std::string::npos) << "lacks " << s << ":\n" << out;
}

TEST_F(DicomLidc, RefusesToGuessBetweenTwoImageSeries) {
  expectBadInput([&] { loadVoxelData(folder_); },
                 {folder_, "2 image series", "series = ", kUidA, kUidB, "1) ", "2) "});
}

TEST_F(DicomLidc, UncompressedSeriesEqualsTheMetaImage) {
  const VoxelData d = loadVoxelData(folder_, seriesOption(kUidA));
  expectSameGrid(d, *mha_);
  expectSameValues(d, *mha_);
  EXPECT_EQ(d.type, ScalarType::UInt8);
  EXPECT_EQ(d.formatRange, mha_->formatRange);
}

TEST_F(DicomLidc, RescaledJpegLsSeriesGivesTheSameHounsfieldValues) {
  const VoxelData d = loadVoxelData(folder_, seriesOption("2"));
  expectSameGrid(d, *mha_);
  expectSameValues(d, *mha_);
  EXPECT_EQ(d.type, ScalarType::Int16);
  // 12 signed stored bits through slope 0.25 and intercept 250.
  EXPECT_DOUBLE_EQ(d.formatRange[0], -2048 * 0.25 + 250);
  EXPECT_DOUBLE_EQ(d.formatRange[1], 2047 * 0.25 + 250);
}

TEST_F(DicomLidc, RefusesAReportAndUnknownSeries) {
  expectBadInput([&] { loadVoxelData(folder_, seriesOption("3")); }, {kUidReport, "not an image"});
  expectBadInput([&] { loadVoxelData(folder_, seriesOption("4")); }, {"series 4 does not exist", kUidA});
  expectBadInput([&] { loadVoxelData(folder_, seriesOption("1.2.3")); }, {"1.2.3", kUidB});
}

// lidc2-bone.toml's scene (iso 180 raw), with fewer flies to keep it quick,
// and location alone: redistribution would amplify the last-bit differences
// the two headers' spacings leave (below) into different neighbour lists.
std::string boneScene(const std::string& file, const std::string& series) {
  return "seed = 1\n[output]\nfiles = [\"bone.png\"]\n[volume]\nfile = \"" + file + "\"\n" +
         (series.empty() ? "" : "series = \"" + series + "\"\n") +
         "[[swarm]]\nname = \"bone\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 180\nstep = 0.012\n"
         "[swarm.visualiser]\ntype = \"Dots\"\n";
}

TEST_F(DicomLidc, RendersTheSameFliesAsTheMetaImage) {
  const test::RanScene ref = test::runSceneText(boneScene(test::sharedData("LIDC2.mha"), ""));
  const test::RanScene dcm = test::runSceneText(boneScene(folder_, "1"));
  const Swarm& a = ref.scene.swarms[0].swarm;
  const Swarm& b = dcm.scene.swarms[0].swarm;
  ASSERT_GT(a.size(), 1000u);
  ASSERT_EQ(a.size(), b.size());
  // Decimal strings cannot hold the MetaImage's spacing 1.4062499999999947
  // (DICOM writes 1.40625), so a fly may differ in its last float bit.
  size_t differ = 0;
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    differ += a.position[i] != b.position[i];
    worst = std::max(worst, double((a.position[i] - b.position[i]).length()));
  }
  EXPECT_LT(worst, 1e-5) << differ << " of " << a.size() << " flies differ";
  // The location jitter's Newton steps carry such a bit to more flies (7%),
  // none of them farther than the bound above.
  EXPECT_LT(differ, a.size() / 8) << "of " << a.size() << " flies";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(ref.volume().patientRotation()(i, j), dcm.volume().patientRotation()(i, j), 1e-12);
}

// ---- every transfer syntax the fixture writes, on a slab of the CT --------

struct SyntaxCase {
  DicomSyntax syntax;
  bool rescaled;  // signed 12-bit with slope/intercept, else 8-bit samples
};

class DicomSyntaxes : public ::testing::TestWithParam<SyntaxCase> {};

TEST_P(DicomSyntaxes, SlabOfTheChestCtRoundTrips) {
  VF_REQUIRE_SHARED(mha, "LIDC2.mha");
  const VoxelData slab = test::slabOf(loadVoxelData(mha), 6);
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.syntax = GetParam().syntax;
  if (GetParam().rescaled) {
    spec.bitsStored = 12;
    spec.isSigned = true;
    spec.slope = 0.5;
    spec.intercept = 100;
  } else {
    spec.bitsAllocated = spec.bitsStored = 8;
  }
  test::writeDicomSeries(slab, spec);
  const DicomListing l = listDicomSeries(spec.dir, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 1u);
  ASSERT_EQ(l.series[0].syntaxes.size(), 1u);
  const VoxelData d = loadVoxelData(spec.dir);
  expectSameGrid(d, slab);
  expectSameValues(d, slab);
}

std::vector<SyntaxCase> syntaxCases() {
  std::vector<SyntaxCase> out;
  for (DicomSyntax s : test::allDicomSyntaxes()) {
    out.push_back({s, false});
    out.push_back({s, true});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllLossless, DicomSyntaxes, ::testing::ValuesIn(syntaxCases()),
                         [](const ::testing::TestParamInfo<SyntaxCase>& i) {
                           return std::string(test::syntaxName(i.param.syntax)) +
                                  (i.param.rescaled ? "_Signed12Rescaled" : "_Unsigned8");
                         });

// JPEG baseline is lossy: the values come back close, not equal.
TEST(DicomSyntaxesLossy, JpegBaselineSlabIsClose) {
  VF_REQUIRE_SHARED(mha, "LIDC2.mha");
  const VoxelData slab = test::slabOf(loadVoxelData(mha), 4);
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.syntax = DicomSyntax::JpegBaseline;
  spec.bitsAllocated = spec.bitsStored = 8;
  test::writeDicomSeries(slab, spec);
  EXPECT_EQ(listDicomSeries(spec.dir, ResourceLimits{}).series[0].syntaxes, std::vector<std::string>{"JPEG baseline"});
  const VoxelData d = loadVoxelData(spec.dir);
  expectSameGrid(d, slab);
  double sum = 0, worst = 0;
  for (size_t i = 0; i < d.values.size(); ++i) {
    const double e = std::abs(double(d.values[i]) - slab.values[i]);
    sum += e;
    worst = std::max(worst, e);
  }
  EXPECT_LT(sum / double(d.values.size()), 2.0);
  EXPECT_LT(worst, 64.0);
}

// ---- refusals, on a small oblique synthetic stack -------------------------

VoxelData obliqueVolume() {
  VoxelData v;
  v.dims = {24, 20, 8};
  v.spacing = {0.8, 0.7, 3.0};
  v.origin = {-40.5, 12.25, 100.0};
  // Rotated 30 degrees about the patient's left-right axis.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  v.direction.setCol(0, {1, 0, 0});
  v.direction.setCol(1, {0, c, s});
  v.direction.setCol(2, {0, -s, c});
  v.type = ScalarType::Int16;
  for (size_t k = 0; k < v.dims[2]; ++k)
    for (size_t j = 0; j < v.dims[1]; ++j)
      for (size_t i = 0; i < v.dims[0]; ++i)
        v.values.push_back(float(int(i * 7 + j * 13 + k * 101) % 900 - 400));
  return v;
}

std::string writeOblique(const std::function<void(size_t, DicomSliceHeader&)>& edit,
                         DicomSyntax syntax = DicomSyntax::ExplicitLittle) {
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.isSigned = true;
  spec.syntax = syntax;
  spec.edit = edit;
  test::writeDicomSeries(obliqueVolume(), spec);
  return spec.dir;
}

TEST(DicomGeometry, ObliqueStackKeepsItsOrientation) {
  const std::string dir = writeOblique(nullptr);
  const VoxelData d = loadVoxelData(dir);
  const VoxelData v = obliqueVolume();
  expectSameGrid(d, v);
  expectSameValues(d, v);
  EXPECT_EQ(d.type, ScalarType::Int16);
}

// European scanners write descriptions in Latin-1 (ISO_IR 100), which is
// not UTF-8: the series must still list and load, the bytes shown as U+FFFD.
TEST(DicomGeometry, ALatin1DescriptionDoesNotMakeTheSeriesUnreadable) {
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/latin1";
  spec.description = "Sch\xe4" "del";
  spec.isSigned = true;
  test::writeDicomSeries(obliqueVolume(), spec);
  const std::string shown = "Sch\xEF\xBF\xBD" "del";
  const DicomListing l = listDicomSeries(spec.dir, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 1u);
  EXPECT_EQ(l.series[0].description, shown);
  EXPECT_EQ(loadVoxelData(spec.dir).dims, obliqueVolume().dims);
  const auto r = test::runCli("info --quiet --list-series --json " + spec.dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["series"][0]["description"], shown);
}

TEST(DicomGeometry, EnhancedMultiFrameFilePlacesFramesByFunctionalGroups) {
  const std::string file = test::scratchDir() + "/enhanced.dcm";
  const VoxelData v = obliqueVolume();
  test::writeDicomMultiFrame(v, file, true);
  const DicomListing l = listDicomSeries(file, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 1u);
  EXPECT_EQ(l.series[0].dims, v.dims);
  const VoxelData d = loadVoxelData(file);
  expectSameGrid(d, v);
  expectSameValues(d, v);
}

TEST(DicomRefusal, InconsistentOrientation) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) {
    if (k == 4) h.row = openvdb::math::Vec3d(0.9998477, 0.0174524, 0);  // one degree off
  });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "inconsistent orientation", "Image Orientation (Patient)"});
}

TEST(DicomRefusal, InconsistentPixelSpacing) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) {
    if (k == 3) h.pixelSpacing[1] *= 1.1;
  });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "inconsistent pixel spacing", "0.88"});
}

TEST(DicomRefusal, MissingSlicesSayWhichPositions) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) { h.skip = k == 3 || k == 4; });
  // Positions along the normal: origin.n + 3k; slices 3 and 4 are gone.
  const VoxelData v = obliqueVolume();
  const double s0 = v.origin.dot(v.direction.col(2));
  auto at = [&](int k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", s0 + 3.0 * k);
    return std::string(buf);
  };
  expectBadInput([&] { loadVoxelData(dir); },
                 {dir, "missing slices", "2 of a 3 mm step", "expected at " + at(3) + ", " + at(4) + " mm"});
}

TEST(DicomRefusal, UnevenSpacing) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) {
    if (k == 5) h.position += h.row.cross(h.column) * 0.9;
  });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "uneven slice spacing", "3.9 mm"});
}

TEST(DicomRefusal, DuplicatePositions) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) {
    if (k == 5) h.position -= h.row.cross(h.column) * 3.0;
  });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "two slices at the same position"});
}

TEST(DicomRefusal, GantryTilt) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) { h.position += h.column * (0.5 * k); });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "gantry tilt", "0.5 mm across"});
}

TEST(DicomRefusal, MixedDimensions) {
  const std::string dir = writeOblique([](size_t k, DicomSliceHeader& h) {
    if (k == 2) h.rows = h.columns = 16;
  });
  expectBadInput([&] { loadVoxelData(dir); }, {dir, "mixed dimensions", "16 x 16", "24 x 20"});
}

TEST(DicomRefusal, ColourImages) {
  VoxelData v = obliqueVolume();
  for (float& x : v.values) x = float(int(std::abs(x)) % 256);  // RGB samples are 8-bit
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.edit = [](size_t, DicomSliceHeader& h) { h.samples = 3; };
  test::writeDicomSeries(v, spec);
  expectBadInput([&] { loadVoxelData(spec.dir); }, {spec.dir, "colour images", "3 samples per pixel", "RGB"});
}

TEST(DicomRefusal, TruncatedPixelData) {
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.isSigned = true;
  const std::vector<std::string> files = test::writeDicomSeries(obliqueVolume(), spec);
  fs::resize_file(files[5], fs::file_size(files[5]) - 300);
  expectBadInput([&] { loadVoxelData(spec.dir); }, {fs::path(files[5]).filename().string(), "truncated"});
}

TEST(DicomRefusal, CorruptCompressedPixelData) {
  DicomSeriesSpec spec;
  spec.dir = test::scratchDir() + "/series";
  spec.isSigned = true;
  spec.syntax = DicomSyntax::Rle;
  const std::vector<std::string> files = test::writeDicomSeries(obliqueVolume(), spec);
  // Cut the RLE fragment short: its segments no longer fill the frame.
  fs::resize_file(files[2], fs::file_size(files[2]) - 200);
  expectBadInput([&] { loadVoxelData(spec.dir); }, {fs::path(files[2]).filename().string()});
}

TEST(DicomRefusal, NotDicomAndEmptyFolders) {
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/fake.dcm", "this is not a DICOM file, just text that is long enough to pass 132 bytes "
                                     "...............................................................\n");
  expectBadInput([&] { loadVoxelData(dir + "/fake.dcm"); }, {"fake.dcm", "not a DICOM file"});
  fs::create_directories(dir + "/empty");
  expectBadInput([&] { loadVoxelData(dir + "/empty"); }, {"empty", "holds no files"});
  fs::create_directories(dir + "/text");
  test::writeText(dir + "/text/a.txt", "hello\n");
  expectBadInput([&] { loadVoxelData(dir + "/text"); }, {"text", "no DICOM files"});
  expectBadInput([&] { loadVoxelData(dir + "/absent.dcm"); }, {"absent.dcm", "does not exist"});
  expectBadInput([&] { loadVoxelData(dir + "/no-such-folder"); }, {"no-such-folder", "does not exist"});
}

TEST(DicomRefusal, SeriesKeyOnlyForDicom) {
  VF_REQUIRE_SHARED(mha, "LIDC2.mha");
  expectBadInput([&] { loadVoxelData(mha, seriesOption("1")); }, {"only meaningful for DICOM"});
}

// ---- real files written by other software (Debian's python3-pydicom) ------

std::string pydicomFile(const std::string& name) {
  const std::string dir = "/usr/lib/python3/dist-packages/pydicom/data/test_files/";
  return fs::exists(dir + name) ? dir + name : "";
}
#define VF_REQUIRE_PYDICOM(var, name)                                                                   \
  const std::string var = pydicomFile(name);                                                           \
  if (var.empty()) GTEST_SKIP() << "pydicom test file " << name << " not found (install python3-pydicom)"

// Each pydicom file of `names` that is installed loads to the grid and
// values of `base` (the same image in another encoding).
void expectEachLoadsLike(const VoxelData& base, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    SCOPED_TRACE(name);
    const std::string path = pydicomFile(name);
    if (path.empty()) continue;
    const VoxelData v = loadVoxelData(path);
    expectSameGrid(v, base);
    expectSameValues(v, base);
  }
}

TEST(DicomPydicom, MrSmallLoadsTheSameInEveryEncoding) {
  VF_REQUIRE_PYDICOM(ref, "MR_small.dcm");
  const VoxelData base = loadVoxelData(ref);
  EXPECT_EQ(base.dims, (std::array<size_t, 3>{64, 64, 1}));
  EXPECT_DOUBLE_EQ(base.spacing[0], 0.3125);
  EXPECT_EQ(base.type, ScalarType::Int16);
  expectEachLoadsLike(base, {"MR_small_implicit.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm",
                             "MR_small_RLE.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm",
                             "MR_small_padded.dcm"});
}

TEST(DicomPydicom, CtSmallIsInHounsfieldUnits) {
  VF_REQUIRE_PYDICOM(ct, "CT_small.dcm");
  const VoxelData v = loadVoxelData(ct);
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{128, 128, 1}));
  const auto [lo, hi] = std::minmax_element(v.values.begin(), v.values.end());
  // Soft tissue and bone of a head slice: values well above air's -1000 HU.
  EXPECT_GT(*hi, 500.f);
  EXPECT_GT(*lo, -1100.f);
}

TEST(DicomPydicom, DeflatedFileLoads) {
  VF_REQUIRE_PYDICOM(path, "image_dfl.dcm");
  const DicomListing l = listDicomSeries(path, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 1u);
  EXPECT_EQ(l.series[0].syntaxes, std::vector<std::string>{"deflated explicit VR little endian"});
  EXPECT_GT(l.series[0].dims[0], 0u);
}

TEST(DicomPydicom, MultiFrameDoseGridInEveryEncoding) {
  VF_REQUIRE_PYDICOM(path, "rtdose.dcm");
  const VoxelData v = loadVoxelData(path);
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{10, 10, 15}));
  EXPECT_DOUBLE_EQ(v.spacing[0], 10.0);
  EXPECT_DOUBLE_EQ(v.spacing[2], 5.0);  // Grid Frame Offset Vector steps
  EXPECT_NEAR(v.origin[2], -761.87, 1e-9);
  EXPECT_EQ(v.type, ScalarType::UInt32);
  EXPECT_NEAR(v.formatRange[1], 4294967295.0 * 1e-6, 1e-6);  // Dose Grid Scaling
  expectEachLoadsLike(v, {"rtdose_rle.dcm", "rtdose_expb.dcm"});
}

TEST(DicomPydicom, DicomdirTreeListsItsSeriesAndLoadsOne) {
  VF_REQUIRE_PYDICOM(dicomdir, "dicomdirtests/DICOMDIR");
  const DicomListing l = listDicomSeries(dicomdir, ResourceLimits{});
  ASSERT_EQ(l.series.size(), 13u);
  expectBadInput([&] { loadVoxelData(dicomdir); }, {"image series", "choose one"});
  // Real series as scanners wrote them: tri-planar localizers (refused:
  // orientation), a CT series of which the tree keeps 4 slices far apart
  // (refused: missing slices), single slices and one regular 5-slice CT.
  size_t loaded = 0, radiographs = 0;
  for (size_t i = 0; i < l.series.size(); ++i) {
    const DicomSeries& s = l.series[i];
    SCOPED_TRACE(describeSeries(s, i + 1));
    if (!s.volume) {
      EXPECT_EQ(s.modality, "CR");
      ++radiographs;
      continue;
    }
    try {
      const VoxelData v = loadVoxelData(dicomdir, seriesOption(std::to_string(i + 1)));
      EXPECT_EQ(v.dims, s.dims);
      if (s.dims[2] == 5) {
        EXPECT_EQ(s.modality, "CT");
        EXPECT_NEAR(v.spacing[2], 2.5, 1e-9);
        EXPECT_LT(*std::min_element(v.values.begin(), v.values.end()), -800.f);  // air, in HU
      }
      ++loaded;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_TRUE(m.find("inconsistent orientation") != std::string::npos ||
                  m.find("missing slices") != std::string::npos)
          << m;
    }
  }
  EXPECT_EQ(radiographs, 3u);
  EXPECT_EQ(loaded, 5u);
  // The folder, searched recursively, holds the same series and one more
  // the DICOMDIR does not index: TINY_ALPHA's 50 CT objects without pixels.
  const DicomListing folder = listDicomSeries(fs::path(dicomdir).parent_path().string(), ResourceLimits{});
  ASSERT_EQ(folder.series.size(), l.series.size() + 1);
  EXPECT_EQ(folder.series[0].files, 50u);
  EXPECT_NE(folder.series[0].note.find("not an image"), std::string::npos) << folder.series[0].note;
  for (const char* variant : {"dicomdirtests/DICOMDIR-implicit", "dicomdirtests/DICOMDIR-bigEnd"}) {
    const std::string p = pydicomFile(variant);
    if (!p.empty()) {
      EXPECT_EQ(listDicomSeries(p, ResourceLimits{}).series.size(), l.series.size()) << variant;
    }
  }
}

TEST(DicomPydicom, DicomdirWithAMissingFileIsRefused) {
  VF_REQUIRE_PYDICOM(dicomdir, "dicomdirtests/DICOMDIR");
  const std::string dir = test::scratchDir() + "/tree";
  fs::copy(fs::path(dicomdir).parent_path(), dir, fs::copy_options::recursive);
  fs::remove(dir + "/77654033/CR1/6154");
  expectBadInput([&] { loadVoxelData(dir + "/DICOMDIR"); }, {"DICOMDIR", "6154", "does not exist"});
}

// Every file pydicom ships, good or deliberately broken, loads or is refused
// with one line; none may crash (GDCM asserts on some: docs/dicom.md).
TEST(DicomPydicom, EveryTestFileLoadsOrIsRefused) {
  VF_REQUIRE_PYDICOM(any, "MR_small.dcm");
  const fs::path dir = fs::path(any).parent_path();
  size_t loaded = 0, refused = 0;
  std::vector<std::string> paths;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) paths.push_back(e.path().string());
  paths.push_back(dir.string());  // and the whole tree as one folder
  std::sort(paths.begin(), paths.end());
  for (const std::string& p : paths) {
    try {
      LoadOptions one;
      const DicomListing l = listDicomSeries(p, ResourceLimits{});
      if (l.series.size() > 1) one.series = "1";
      loadVoxelData(p, one);
      ++loaded;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << p << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GE(loaded, 20u);
  EXPECT_GE(refused, 20u);
}

TEST(DicomPydicom, RefusesNonVolumes) {
  if (const std::string p = pydicomFile("rtstruct.dcm"); !p.empty())
    expectBadInput([&] { loadVoxelData(p); }, {"rtstruct.dcm", "not an image"});
  if (const std::string p = pydicomFile("SC_rgb_rle.dcm"); !p.empty())
    expectBadInput([&] { loadVoxelData(p); }, {"SC_rgb_rle.dcm", "colour"});
  if (const std::string p = pydicomFile("MR_truncated.dcm"); !p.empty())
    expectBadInput([&] { loadVoxelData(p); }, {"MR_truncated.dcm", "truncated"});
}

}  // namespace
