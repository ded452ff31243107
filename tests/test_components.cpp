// Connected components (volume/components.h), the NRRD label-map writer
// (output/nrrd_writer.h) and `volumeflies labels`: sizes and order, 6 vs
// 26 connectivity, geometry kept, the .seg.nrrd round trip through the
// reader and the segment metadata, and the command's refusals.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "output/nrrd_writer.h"
#include "output/vdb_writer.h"
#include "test_support.h"
#include "volume/components.h"
#include "volume/label_table.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"

using namespace vf;
namespace fs = std::filesystem;

namespace {

// 40 x 30 x 20 voxels of 0 with a non-trivial grid (spacing, origin, a
// rotation about z), in RAS so the frame is carried too.
VoxelData emptyGrid() {
  VoxelData v;
  v.dims = {40, 30, 20};
  v.spacing = {0.5, 0.75, 2.0};
  v.origin = {-12.5, 30.25, 7.0};
  const double c = std::cos(0.3), s = std::sin(0.3);
  v.direction = openvdb::math::Mat3d(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
  v.space = "RAS";
  v.type = ScalarType::Int16;
  v.source = "synthetic";
  v.values.assign(v.voxelCount(), 0.0f);
  return v;
}

size_t index(const VoxelData& v, size_t x, size_t y, size_t z) { return x + v.dims[0] * (y + v.dims[1] * z); }

void addSphere(VoxelData& v, double cx, double cy, double cz, double r, float value) {
  for (size_t z = 0; z < v.dims[2]; ++z)
    for (size_t y = 0; y < v.dims[1]; ++y)
      for (size_t x = 0; x < v.dims[0]; ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= r * r) v.values[index(v, x, y, z)] = value;
}

// Two separate spheres (the second larger) and a 2x2x2 blob.
VoxelData twoSpheresAndBlob() {
  VoxelData v = emptyGrid();
  addSphere(v, 8, 8, 8, 4.0, 300.0f);
  addSphere(v, 26, 18, 10, 6.0, 500.0f);
  for (size_t z = 16; z < 18; ++z)
    for (size_t y = 25; y < 27; ++y)
      for (size_t x = 35; x < 37; ++x) v.values[index(v, x, y, z)] = 400.0f;
  return v;
}

uint64_t countOf(const VoxelData& v, float value) {
  uint64_t n = 0;
  for (float x : v.values) n += x == value ? 1 : 0;
  return n;
}

}  // namespace

TEST(Components, SeparatedSpheresSortedBySizeBlobDropped) {
  const VoxelData v = twoSpheresAndBlob();
  ComponentOptions o;
  o.lo = 200;
  o.minVoxels = 20;
  const ComponentResult r = labelComponents(v, o);
  EXPECT_EQ(r.found, 3u);
  ASSERT_EQ(r.components.size(), 2u);
  EXPECT_GT(r.components[0].voxels, r.components[1].voxels);
  // Label 1 is the larger sphere (centre 26, 18, 10), label 2 the smaller.
  EXPECT_EQ(r.labels.values[index(v, 26, 18, 10)], 1.0f);
  EXPECT_EQ(r.labels.values[index(v, 8, 8, 8)], 2.0f);
  EXPECT_EQ(r.labels.values[index(v, 35, 25, 16)], 0.0f);  // the blob, 8 voxels
  EXPECT_EQ(countOf(r.labels, 1.0f), r.components[0].voxels);
  EXPECT_EQ(countOf(r.labels, 2.0f), r.components[1].voxels);
  EXPECT_EQ(r.components[1].lo, (std::array<size_t, 3>{4, 4, 4}));
  EXPECT_EQ(r.components[1].hi, (std::array<size_t, 3>{12, 12, 12}));
  // The input's grid, as a uint16 label map.
  EXPECT_EQ(r.labels.dims, v.dims);
  EXPECT_EQ(r.labels.spacing, v.spacing);
  EXPECT_EQ(r.labels.origin, v.origin);
  EXPECT_TRUE(r.labels.direction.eq(v.direction, 0.0));
  EXPECT_EQ(r.labels.space, "RAS");
  EXPECT_EQ(r.labels.type, ScalarType::UInt16);
  EXPECT_EQ(r.labels.source, "synthetic");

  // max_components, the upper bound and no minimum size.
  o.minVoxels = 1;
  o.maxComponents = 1;
  EXPECT_EQ(labelComponents(v, o).components.size(), 1u);
  o.maxComponents = 0;
  EXPECT_EQ(labelComponents(v, o).components.size(), 3u);
  o.hi = 450;  // the larger sphere (500) leaves the mask
  const ComponentResult upper = labelComponents(v, o);
  ASSERT_EQ(upper.components.size(), 2u);
  EXPECT_EQ(upper.labels.values[index(v, 8, 8, 8)], 1.0f);
  EXPECT_EQ(upper.components[1].voxels, 8u);
}

TEST(Components, TiesGoToTheLowestVoxelIndex) {
  VoxelData v = emptyGrid();
  v.values[index(v, 30, 20, 15)] = 1;  // later in the scan
  v.values[index(v, 2, 3, 16)] = 1;
  v.values[index(v, 2, 3, 1)] = 1;
  ComponentOptions o;
  o.lo = 1;
  const ComponentResult r = labelComponents(v, o);
  ASSERT_EQ(r.components.size(), 3u);
  EXPECT_EQ(r.labels.values[index(v, 2, 3, 1)], 1.0f);
  EXPECT_EQ(r.labels.values[index(v, 30, 20, 15)], 2.0f);
  EXPECT_EQ(r.labels.values[index(v, 2, 3, 16)], 3.0f);
  EXPECT_EQ(r.components[0].firstVoxel, index(v, 2, 3, 1));
}

TEST(Components, SixVersusTwentySixConnectivity) {
  VoxelData v = emptyGrid();
  v.values[index(v, 5, 5, 5)] = 1;
  v.values[index(v, 6, 6, 6)] = 1;  // touches the first only at a corner
  v.values[index(v, 20, 5, 5)] = 1;
  v.values[index(v, 21, 6, 5)] = 1;  // an edge
  ComponentOptions o;
  o.lo = 1;
  o.connectivity = 6;
  const ComponentResult six = labelComponents(v, o);
  EXPECT_EQ(six.found, 4u);
  // All of one voxel: the order is the scan order of their lowest voxels.
  EXPECT_EQ(six.labels.values[index(v, 5, 5, 5)], 1.0f);
  EXPECT_EQ(six.labels.values[index(v, 20, 5, 5)], 2.0f);
  EXPECT_EQ(six.labels.values[index(v, 21, 6, 5)], 3.0f);
  EXPECT_EQ(six.labels.values[index(v, 6, 6, 6)], 4.0f);
  o.connectivity = 26;
  const ComponentResult all = labelComponents(v, o);
  ASSERT_EQ(all.found, 2u);
  EXPECT_EQ(all.labels.values[index(v, 5, 5, 5)], 1.0f);
  EXPECT_EQ(all.labels.values[index(v, 6, 6, 6)], 1.0f);
  EXPECT_EQ(all.labels.values[index(v, 21, 6, 5)], 2.0f);
  // A U shape whose arms meet late in the scan merges into one.
  VoxelData u = emptyGrid();
  for (size_t y = 0; y < 10; ++y) u.values[index(u, 3, y, 0)] = u.values[index(u, 9, y, 0)] = 1;
  for (size_t x = 3; x <= 9; ++x) u.values[index(u, x, 10, 0)] = 1;
  o.connectivity = 6;
  EXPECT_EQ(labelComponents(u, o).found, 1u);
}

// Random noise against a plain flood fill with an explicit queue: the same
// partition, the same sizes in the same order.
TEST(Components, MatchesAFloodFillOnNoise) {
  VoxelData v = emptyGrid();
  uint64_t state = 12345;
  for (float& x : v.values) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    x = float((state >> 33) % 100);
  }
  for (int connectivity : {6, 26}) {
    ComponentOptions o;
    o.lo = 55;
    o.connectivity = connectivity;
    const ComponentResult r = labelComponents(v, o);
    std::vector<int> seen(v.voxelCount(), -1);
    std::vector<std::pair<uint64_t, size_t>> sizes;  // voxels, first voxel
    for (size_t start = 0; start < v.voxelCount(); ++start) {
      if (seen[start] >= 0 || v.values[start] < 55) continue;
      std::vector<size_t> queue{start};
      seen[start] = int(sizes.size());
      for (size_t q = 0; q < queue.size(); ++q) {
        const size_t i = queue[q];
        const long x = long(i % v.dims[0]), y = long(i / v.dims[0] % v.dims[1]), z = long(i / (v.dims[0] * v.dims[1]));
        for (long dz = -1; dz <= 1; ++dz)
          for (long dy = -1; dy <= 1; ++dy)
            for (long dx = -1; dx <= 1; ++dx) {
              const long m = std::abs(dx) + std::abs(dy) + std::abs(dz);
              if (m == 0 || (connectivity == 6 && m > 1)) continue;
              const long a = x + dx, b = y + dy, c = z + dz;
              if (a < 0 || b < 0 || c < 0 || a >= long(v.dims[0]) || b >= long(v.dims[1]) || c >= long(v.dims[2])) continue;
              const size_t j = index(v, size_t(a), size_t(b), size_t(c));
              if (seen[j] >= 0 || v.values[j] < 55) continue;
              seen[j] = seen[start];
              queue.push_back(j);
            }
      }
      sizes.push_back({queue.size(), start});
    }
    ASSERT_EQ(r.found, sizes.size()) << connectivity;
    std::vector<size_t> order(sizes.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return sizes[a].first != sizes[b].first ? sizes[a].first > sizes[b].first : sizes[a].second < sizes[b].second;
    });
    std::vector<float> rank(sizes.size());
    for (size_t k = 0; k < order.size(); ++k) rank[order[k]] = float(k + 1);
    for (size_t i = 0; i < v.voxelCount(); ++i)
      ASSERT_EQ(r.labels.values[i], seen[i] < 0 ? 0.0f : rank[size_t(seen[i])]) << connectivity << " voxel " << i;
  }
}

TEST(Components, RefusesAnEmptyRangeAndBadConnectivity) {
  const VoxelData v = twoSpheresAndBlob();
  ComponentOptions o;
  o.lo = 300;
  o.hi = 200;
  test::expectBadInput([&] { labelComponents(v, o); }, {"synthetic", "300..200"});
  o.hi = 400;
  o.connectivity = 18;
  test::expectBadInput([&] { labelComponents(v, o); }, {"connectivity 18"});
  o.connectivity = 6;
  o.limits.maxMemory = 1000;
  test::expectBadInput([&] { labelComponents(v, o); }, {"--max-memory"});
}

TEST(Components, NrrdRoundTripKeepsValuesGridAndSegments) {
  const std::string dir = test::scratchDir();
  ComponentOptions o;
  o.lo = 200;
  o.minVoxels = 20;
  const ComponentResult r = labelComponents(twoSpheresAndBlob(), o);
  const std::map<std::string, std::string> meta = {
      {"Segment0_ID", "Segment_1"},        {"Segment0_Name", "bone 1"},       {"Segment0_LabelValue", "1"},
      {"Segment0_Color", "0.25 0.5 1"},    {"Segment0_Layer", "0"},           {"Segment1_ID", "Segment_2"},
      {"Segment1_Name", "bone\\2\nline"}, {"Segment1_LabelValue", "2"},      {"Segment1_Color", "1 0 0"},
      {"Segment1_Layer", "0"},             {"Segmentation_MasterRepresentation", "Binary labelmap"}};
  const std::string path = dir + "/two.seg.nrrd";
  writeLabelNrrd(r.labels, path, meta);
  const VoxelData back = loadVoxelData(path);
  EXPECT_EQ(back.dims, r.labels.dims);
  EXPECT_EQ(back.type, ScalarType::UInt16);
  EXPECT_EQ(back.space, "RAS");
  EXPECT_EQ(back.values, r.labels.values);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(back.spacing[i], r.labels.spacing[i], 1e-12);
    EXPECT_DOUBLE_EQ(back.origin[i], r.labels.origin[i]);
  }
  EXPECT_TRUE(back.direction.eq(r.labels.direction, 1e-12));
  EXPECT_EQ(back.metadata, meta);
  const LabelTable t = labelTableFromMetadata(back.metadata, path);
  ASSERT_EQ(t.labels.size(), 2u);
  EXPECT_EQ(t.labels[0].name, "bone 1");
  EXPECT_EQ(t.labels[0].value, 1);
  EXPECT_TRUE(t.labels[0].hasColour);
  EXPECT_DOUBLE_EQ(t.labels[0].colour.b, 1.0);
  EXPECT_DOUBLE_EQ(t.labels[0].colour.g, 0.5);
  EXPECT_EQ(t.labels[1].name, "bone\\2\nline");
  EXPECT_EQ(t.labels[1].value, 2);
  EXPECT_DOUBLE_EQ(t.labels[1].colour.r, 1.0);
  const std::vector<LabelStats> stats = labelStatistics(back, path);
  ASSERT_EQ(stats.size(), 3u);
  EXPECT_EQ(stats[1].voxels, r.components[0].voxels);

  // A sample that is not a uint16 label leaves nothing behind, and an
  // existing file stays as it was.
  VoxelData bad = r.labels;
  bad.values[7] = 2.5f;
  test::expectBadInput([&] { writeLabelNrrd(bad, path, {}); }, {path, "2.5"});
  bad.values[7] = 70000.0f;
  test::expectBadInput([&] { writeLabelNrrd(bad, dir + "/new.nrrd", {}); }, {"0..65535"});
  EXPECT_FALSE(fs::exists(dir + "/new.nrrd"));
  EXPECT_EQ(loadVoxelData(path).values, r.labels.values);
  test::expectBadInput([&] { writeLabelNrrd(r.labels, dir + "/k.nrrd", {{"a:=b", "c"}}); }, {"\":=\""});
  EXPECT_EQ(fs::directory_iterator(dir) == fs::directory_iterator(), false);
  size_t files = 0;
  for (auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1u);  // only two.seg.nrrd: no temporary file left
}

TEST(Components, CliLabelsThePhantomsBones) {
  const std::string dir = test::scratchDir();
  // What `volumeflies phantom --shape head --size 48 -o head.vdb` writes.
  writeVdb(makePhantom(PhantomShape::Head, 48, 1, 0), dir + "/head.vdb");
  const std::string out = dir + "/bones.seg.nrrd";
  const auto r = test::runCli("labels " + dir + "/head.vdb -o " + out +
                              " --min 200 --components 4 --min-voxels 10 --name bone --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["components"].size(), 1u);
  ASSERT_LE(j["components"].size(), 4u);
  uint64_t previous = UINT64_MAX;
  for (size_t i = 0; i < j["components"].size(); ++i) {
    const auto& c = j["components"][i];
    EXPECT_EQ(c["value"], i + 1);
    EXPECT_EQ(c["name"], "bone " + std::to_string(i + 1));
    EXPECT_LE(c["voxels"].get<uint64_t>(), previous);
    EXPECT_GE(c["voxels"].get<uint64_t>(), 10u);
    previous = c["voxels"].get<uint64_t>();
  }
  EXPECT_TRUE(j["max"].is_null());

  const auto info = test::runCli("info --json " + out);
  ASSERT_EQ(info.code, 0) << info.err;
  const auto ij = nlohmann::json::parse(info.out);
  EXPECT_EQ(ij["type"], "uint16");
  EXPECT_EQ(ij["dims"], nlohmann::json::array({48, 48, 48}));
  size_t named = 0;
  for (const auto& row : ij["labels"]) {
    if (row["value"] == 0) continue;
    ++named;
    const size_t value = row["value"].get<size_t>();
    EXPECT_EQ(row["name"], "bone " + std::to_string(value));
    EXPECT_EQ(row["voxels"], j["components"][value - 1]["voxels"]);
    EXPECT_EQ(row["colour"], j["components"][value - 1]["colour"]);
  }
  EXPECT_EQ(named, j["components"].size());

  // The text listing: one line per component.
  const auto text = test::runCli("labels -q " + dir + "/head.vdb -o " + dir + "/one.seg.nrrd --min 200 --name skull");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("         1  skull "), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("skull 1"), std::string::npos) << text.out;
}

TEST(Components, CliRefusesBadRangesAndLeavesNoFile) {
  const std::string dir = test::scratchDir();
  writeVdb(makePhantom(PhantomShape::Sphere, 16, 1, 0), dir + "/s.vdb");
  const std::string out = dir + "/x.seg.nrrd";
  const auto swapped = test::runCli("labels " + dir + "/s.vdb -o " + out + " --min 300 --max 200");
  EXPECT_EQ(swapped.code, 2);
  EXPECT_NE(swapped.err.find("--min 300 is above --max 200"), std::string::npos) << swapped.err;
  EXPECT_EQ(std::count(swapped.err.begin(), swapped.err.end(), '\n'), 1);
  const auto empty = test::runCli("labels " + dir + "/s.vdb -o " + out + " --min 1000");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("no voxel has a value in 1000..inf"), std::string::npos) << empty.err;
  EXPECT_EQ(test::runCli("labels " + dir + "/s.vdb -o " + out + " --min 1 --connectivity 18").code, 2);
  EXPECT_EQ(test::runCli("labels " + dir + "/s.vdb -o " + dir + "/x.vdb --min 1").code, 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir + "/x.vdb"));
}
