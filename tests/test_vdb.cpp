// OpenVDB writer and loader tests: writeVdb → loadVdb round trips, grids
// written directly with OpenVDB (choice by name, double grids, foreign
// transforms), and the failure cases.
#include <openvdb/openvdb.h>
#include <openvdb/math/Maps.h>

#include "core/file_io.h"
#include "test_support.h"
#include "volume/loaders/loaders.h"
#include "output/vdb_writer.h"

namespace vf {
namespace {

using test::expectBadInput;
using test::scratchDir;
namespace fs = std::filesystem;

LoadOptions gridOption(const std::string& grid) {
  LoadOptions o;
  o.grid = grid;
  return o;
}

// 5 x 4 x 3 raw CT-like values with zero borders (zeros are background in
// OpenVDB and must still survive the round trip) and negatives.
VoxelData sample() {
  VoxelData v;
  v.dims = {5, 4, 3};
  v.spacing = {0.5, 1.0, 2.0};
  v.origin = {10.0, -5.0, 3.0};
  // Rotation by 90° about z: index x runs along world y, index y along -x.
  v.direction = openvdb::math::Mat3d(0, -1, 0, 1, 0, 0, 0, 0, 1);
  v.type = ScalarType::Int16;
  v.formatRange = {-32768.0 * 2 + 1, 32767.0 * 2 + 1};
  v.values.resize(v.voxelCount());
  for (size_t k = 0, n = 0; k < 3; ++k)
    for (size_t j = 0; j < 4; ++j)
      for (size_t i = 0; i < 5; ++i, ++n) {
        const bool border = i == 0 || j == 0 || k == 0 || i == 4;
        v.values[n] = border ? 0.0f : float(n) * 10.0f - 1024.0f;
      }
  return v;
}

void expectSameGeometry(const VoxelData& got, const VoxelData& want) {
  EXPECT_EQ(got.dims, want.dims);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(got.spacing[i], want.spacing[i], 1e-9);
    EXPECT_NEAR(got.origin[i], want.origin[i], 1e-9);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got.direction[i][j], want.direction[i][j], 1e-9);
  }
}

TEST(Vdb, WriteReadRoundTripPreservesValuesGeometryAndType) {
  auto dir = scratchDir();
  const VoxelData in = sample();
  writeVdb(in, dir + "/ct.vdb");
  VoxelData out = loadVdb(dir + "/ct.vdb", {});
  expectSameGeometry(out, in);
  EXPECT_EQ(out.type, ScalarType::Int16);
  EXPECT_EQ(out.formatRange, in.formatRange);
  EXPECT_EQ(out.values, in.values);
  EXPECT_EQ(out.source, dir + "/ct.vdb");
}

TEST(Vdb, WrittenGridIsNamedDensityAndHoldsRawValues) {
  auto dir = scratchDir();
  writeVdb(sample(), dir + "/ct.vdb");
  openvdb::initialize();
  openvdb::io::File file(dir + "/ct.vdb");
  file.open(false);
  auto grids = file.getGrids();
  ASSERT_EQ(grids->size(), 1u);
  auto grid = openvdb::GridBase::grid<openvdb::FloatGrid>((*grids)[0]);
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->getName(), "density");
  EXPECT_EQ(grid->metaValue<std::string>("vf_type"), "int16");
  // Index (1,1,1) = voxel 1 + 5 * (1 + 4 * 1) = 26.
  EXPECT_FLOAT_EQ(grid->tree().getValue(openvdb::Coord(1, 1, 1)), 26 * 10.0f - 1024.0f);
  // World position of index (1,0,0) is origin + spacing_x along world y.
  auto w = grid->indexToWorld(openvdb::Coord(1, 0, 0));
  EXPECT_NEAR(w[0], 10.0, 1e-9);
  EXPECT_NEAR(w[1], -4.5, 1e-9);
}

TEST(Vdb, UnsetFormatRangeIsLeftForTheReader) {
  auto dir = scratchDir();
  VoxelData in = sample();
  in.type = ScalarType::UInt8;
  in.formatRange = {0.0, 0.0};
  for (float& x : in.values) x = std::abs(x) > 255 ? 255.0f : std::abs(x);
  writeVdb(in, dir + "/u8.vdb");
  VoxelData out = loadVdb(dir + "/u8.vdb", {});
  EXPECT_EQ(out.type, ScalarType::UInt8);
  EXPECT_EQ(out.formatRange[0], 0.0);
  EXPECT_EQ(out.formatRange[1], 0.0);
  finaliseRanges(out);
  EXPECT_EQ(out.formatRange[1], 255.0);
}

TEST(Vdb, SameInputGivesIdenticalBytes) {
  auto dir = scratchDir();
  writeVdb(sample(), dir + "/a.vdb");
  writeVdb(sample(), dir + "/b.vdb");
  // OpenVDB's random header UUID is replaced by a content hash.
  EXPECT_EQ(readFileBytes(dir + "/a.vdb", ResourceLimits{}), readFileBytes(dir + "/b.vdb", ResourceLimits{}));
  VoxelData other = sample();
  other.values[0] += 1.0f;
  writeVdb(other, dir + "/c.vdb");
  auto a = readFileBytes(dir + "/a.vdb", ResourceLimits{}), c = readFileBytes(dir + "/c.vdb", ResourceLimits{});
  EXPECT_NE(std::vector<uint8_t>(a.begin() + 21, a.begin() + 57), std::vector<uint8_t>(c.begin() + 21, c.begin() + 57));
  // And the file still reads.
  EXPECT_EQ(loadVdb(dir + "/a.vdb", {}).values, sample().values);
}

// ---- grids written directly with OpenVDB -----------------------------------

openvdb::FloatGrid::Ptr filledFloat(const std::string& name, float value,
                                    const openvdb::CoordBBox& box) {
  auto g = openvdb::FloatGrid::create(0.0f);
  g->setName(name);
  g->denseFill(box, value, true);
  return g;
}

std::string writeGrids(const std::string& path, const openvdb::GridPtrVec& grids) {
  openvdb::io::File file(path);
  file.write(grids);
  file.close();
  return path;
}

const openvdb::CoordBBox kBox(openvdb::Coord(0), openvdb::Coord(3, 2, 1));

// A file named `name` holding only `grid` is refused with the fragments.
void expectGridRefused(const std::string& name, const openvdb::GridBase::Ptr& grid,
                       const std::vector<std::string>& fragments) {
  const std::string path = writeGrids(scratchDir() + "/" + name, {grid});
  expectBadInput([&] { loadVdb(path, {}); }, fragments);
}

std::string writeThreeGrids(const std::string& dir) {
  openvdb::initialize();
  auto vec = openvdb::Vec3SGrid::create();
  vec->setName("velocity");
  vec->denseFill(kBox, openvdb::Vec3s(1, 2, 3), true);
  return writeGrids(dir + "/multi.vdb",
                    {vec, filledFloat("first", 1.5f, kBox), filledFloat("second", 7.0f, kBox)});
}

TEST(Vdb, PicksFirstFloatGridInFileOrder) {
  auto dir = scratchDir();
  VoxelData v = loadVdb(writeThreeGrids(dir), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{4, 3, 2}));
  EXPECT_FLOAT_EQ(v.values[0], 1.5f);
  EXPECT_EQ(v.type, ScalarType::Float32);
  EXPECT_EQ(v.formatRange[1], 0.0);
}

TEST(Vdb, ChoosesGridByName) {
  auto dir = scratchDir();
  VoxelData v = loadVdb(writeThreeGrids(dir), gridOption("second"));
  EXPECT_FLOAT_EQ(v.values[5], 7.0f);
}

TEST(Vdb, UnknownGridNameListsTheGrids) {
  auto dir = scratchDir();
  auto path = writeThreeGrids(dir);
  expectBadInput([&] { loadVdb(path, gridOption("pressure")); },
                 {"multi.vdb", "no grid named \"pressure\"", "\"velocity\" (vec3s)",
                  "\"first\" (float)", "\"second\" (float)"});
}

TEST(Vdb, NonFloatGridByNameIsBadInput) {
  auto dir = scratchDir();
  auto path = writeThreeGrids(dir);
  expectBadInput([&] { loadVdb(path, gridOption("velocity")); }, {"multi.vdb", "velocity", "vec3s"});
}

TEST(Vdb, FileWithoutFloatGridsIsBadInput) {
  openvdb::initialize();
  auto ints = openvdb::Int32Grid::create();
  ints->setName("labels");
  ints->denseFill(kBox, 3, true);
  expectGridRefused("ints.vdb", ints, {"ints.vdb", "no float or double grid", "labels"});
}

TEST(Vdb, DoubleGridIsConverted) {
  auto dir = scratchDir();
  openvdb::initialize();
  auto g = openvdb::DoubleGrid::create(0.0);
  g->setName("d");
  g->tree().setValue(openvdb::Coord(0, 0, 0), 0.25);
  g->tree().setValue(openvdb::Coord(1, 1, 1), -3.5);
  VoxelData v = loadVdb(writeGrids(dir + "/d.vdb", {g}), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{2, 2, 2}));
  EXPECT_FLOAT_EQ(v.values[0], 0.25f);
  EXPECT_FLOAT_EQ(v.values[7], -3.5f);
  EXPECT_FLOAT_EQ(v.values[1], 0.0f);  // inactive voxels inside the box read as background
}

TEST(Vdb, ForeignGridUsesActiveBoxAndScaleTranslateTransform) {
  auto dir = scratchDir();
  openvdb::initialize();
  auto g = filledFloat("fog", 0.5f,
                       openvdb::CoordBBox(openvdb::Coord(2, -3, 4), openvdb::Coord(4, -2, 4)));
  g->setTransform(openvdb::math::Transform::Ptr(new openvdb::math::Transform(
      openvdb::math::MapBase::Ptr(new openvdb::math::ScaleTranslateMap(
          openvdb::math::Vec3d(0.5, 2, 3), openvdb::math::Vec3d(1, 1, 1))))));
  VoxelData v = loadVdb(writeGrids(dir + "/fog.vdb", {g}), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{3, 2, 1}));
  EXPECT_NEAR(v.spacing[0], 0.5, 1e-12);
  EXPECT_NEAR(v.spacing[1], 2.0, 1e-12);
  EXPECT_NEAR(v.spacing[2], 3.0, 1e-12);
  // World of the box's minimum voxel (2,-3,4).
  EXPECT_NEAR(v.origin[0], 2.0, 1e-12);
  EXPECT_NEAR(v.origin[1], -5.0, 1e-12);
  EXPECT_NEAR(v.origin[2], 13.0, 1e-12);
  EXPECT_EQ(v.direction, openvdb::math::Mat3d::identity());
}

TEST(Vdb, FrustumTransformIsBadInput) {
  openvdb::initialize();
  auto g = filledFloat("f", 1.0f, kBox);
  g->setTransform(openvdb::math::Transform::createFrustumTransform(
      openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(10)), 0.5, 2.0, 1.0));
  expectGridRefused("frustum.vdb", g, {"frustum.vdb", "non-linear", "frustum"});
}

TEST(Vdb, EmptyGridIsBadInput) {
  openvdb::initialize();
  auto g = openvdb::FloatGrid::create(0.0f);
  g->setName("empty");
  expectGridRefused("empty.vdb", g, {"empty.vdb", "\"empty\"", "no active voxels"});
}

TEST(Vdb, UnknownVfTypeMetadataIsBadInput) {
  openvdb::initialize();
  auto g = filledFloat("density", 1.0f, kBox);
  g->insertMeta("vf_type", openvdb::StringMetadata("uint12"));
  expectGridRefused("meta.vdb", g, {"meta.vdb", "vf_type", "uint12"});
}

// ---- bad files and failed writes -------------------------------------------

TEST(Vdb, NotAVdbFileIsBadInput) {
  auto dir = scratchDir();
  test::writeText(dir + "/fake.vdb", "this is not an OpenVDB file at all, just text");
  expectBadInput([&] { loadVdb(dir + "/fake.vdb", {}); }, {"fake.vdb", "cannot read VDB"});
}

TEST(Vdb, MissingFileIsBadInput) {
  auto dir = scratchDir();
  expectBadInput([&] { loadVdb(dir + "/nothing.vdb", {}); }, {"nothing.vdb"});
}

// Every cut must fail quickly with a short message: OpenVDB's own file
// reader took minutes and gigabytes on some of these.
// A byte-mutated 4x4x4 .vdb on which OpenVDB's own reader corrupts the heap
// and aborts (glibc: "malloc(): corrupted top size" in the Release build):
// the read happens in a child process, so it is one line and exit 2 here
// (docs/robustness.md).
TEST(Vdb, ACrashInsideOpenVdbsReaderIsBadInput) {
  const std::string path = std::string(VF_SOURCE_DIR) + "/fuzz/regressions/vdb/openvdb-abort.vdb";
  expectBadInput([&] { loadVdb(path, {}); }, {"openvdb-abort.vdb", "cannot read VDB file"});
  const test::CliResult r = test::runCli("info --quiet " + path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
}

TEST(Vdb, TruncatedFileIsBadInput) {
  auto dir = scratchDir();
  writeVdb(sample(), dir + "/full.vdb");
  auto bytes = readFileBytes(dir + "/full.vdb", ResourceLimits{});
  for (size_t keep = 0; keep < bytes.size(); keep += keep < 600 ? 7 : 101) {
    SCOPED_TRACE(keep);
    test::writeBytes(dir + "/cut.vdb", bytes.data(), keep);
    expectBadInput([&] { loadVdb(dir + "/cut.vdb", {}); }, {"cut.vdb", "cannot read VDB"});
  }
  test::writeBytes(dir + "/cut.vdb", bytes.data(), bytes.size() - 1);
  expectBadInput([&] { loadVdb(dir + "/cut.vdb", {}); }, {"cut.vdb", "truncated"});
}

TEST(Vdb, CorruptFileIsBadInput) {
  auto dir = scratchDir();
  writeVdb(sample(), dir + "/ok.vdb");
  auto bytes = readFileBytes(dir + "/ok.vdb", ResourceLimits{});
  for (size_t i = bytes.size() / 2; i < bytes.size(); ++i) bytes[i] ^= 0xA5;
  test::writeBytes(dir + "/bad.vdb", bytes.data(), bytes.size());
  expectBadInput([&] { loadVdb(dir + "/bad.vdb", {}); }, {"bad.vdb", "cannot read VDB"});
}

TEST(Vdb, DirectoryIsBadInput) {
  auto dir = scratchDir();
  fs::create_directories(dir + "/dir.vdb");
  expectBadInput([&] { loadVdb(dir + "/dir.vdb", {}); }, {"dir.vdb", "directory"});
}

std::vector<std::string> listDir(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(Vdb, FailedWriteToADirectoryLeavesNoFile) {
  auto dir = scratchDir();
  fs::create_directories(dir + "/out.vdb");
  expectBadInput([&] { writeVdb(sample(), dir + "/out.vdb"); }, {"out.vdb"});
  EXPECT_EQ(listDir(dir), std::vector<std::string>{"out.vdb"});  // no temp file left
  EXPECT_TRUE(fs::is_directory(dir + "/out.vdb"));
  EXPECT_TRUE(fs::is_empty(dir + "/out.vdb"));
}

TEST(Vdb, FailedWriteUnderAFileLeavesNoFile) {
  auto dir = scratchDir();
  test::writeText(dir + "/plain", "x");
  expectBadInput([&] { writeVdb(sample(), dir + "/plain/out.vdb"); }, {"plain/out.vdb"});
  EXPECT_EQ(listDir(dir), std::vector<std::string>{"plain"});
}

TEST(Vdb, RewriteReplacesTheFileAndLeavesNoTemporaries) {
  auto dir = scratchDir();
  writeVdb(sample(), dir + "/again.vdb");
  VoxelData changed = sample();
  changed.values[7] = 42.0f;
  writeVdb(changed, dir + "/again.vdb");
  EXPECT_FLOAT_EQ(loadVdb(dir + "/again.vdb", {}).values[7], 42.0f);
  EXPECT_EQ(listDir(dir), std::vector<std::string>{"again.vdb"});
}

}  // namespace
}  // namespace vf
