// MetaImage loader tests: small .mha/.mhd files written here (every element
// type, both byte orders, zlib, separate and per-slice data files, geometry
// fields), malformed headers and data, and the real LIDC2.mha scan.
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volume/loaders/loaders.h"

namespace {

using vf::ScalarType;
using vf::VoxelData;
using vf::test::expectBadInput;
using vf::test::scratchDir;
using vf::test::writeBytes;

// 3 x 2 x 2 voxels: distinct, and negative where the type allows.
std::vector<double> sampleValues(bool isSigned) {
  std::vector<double> v;
  for (int i = 0; i < 12; ++i) v.push_back(isSigned ? i * 3 - 17 : i * 7 + 1);
  return v;
}

template <typename T>
std::vector<uint8_t> encode(const std::vector<double>& values, bool bigEndian) {
  return vf::test::encodeSamples<T>(values, bigEndian);
}

std::vector<uint8_t> zlibOf(const std::vector<uint8_t>& raw) { return vf::test::deflateBytes(raw, false, 9); }

std::string header(const std::string& type, const std::string& extra = "",
                   const std::string& dataFile = "LOCAL") {
  return "ObjectType = Image\nNDims = 3\nDimSize = 3 2 2\nElementType = " + type + "\n" + extra +
         "ElementDataFile = " + dataFile + "\n";
}

std::string writeMha(const std::string& path, const std::string& head,
                     const std::vector<uint8_t>& data) {
  std::vector<uint8_t> bytes(head.begin(), head.end());
  bytes.insert(bytes.end(), data.begin(), data.end());
  writeBytes(path, bytes.data(), bytes.size());
  return path;
}

std::vector<uint8_t> uchar12() { return encode<uint8_t>(sampleValues(false), false); }

template <typename T>
void roundTrip(const std::string& dir, const char* metType, ScalarType type, bool isSigned,
               bool bigEndian) {
  SCOPED_TRACE(std::string(metType) + (bigEndian ? " big-endian" : " little-endian"));
  const std::vector<double> values = sampleValues(isSigned);
  const std::string order =
      std::string("BinaryDataByteOrderMSB = ") + (bigEndian ? "True" : "False") + "\n";
  const std::string path = dir + "/" + metType + (bigEndian ? "_be" : "_le") + ".mha";
  writeMha(path, header(metType, order), encode<T>(values, bigEndian));
  const VoxelData v = vf::loadMetaImage(path, {});
  EXPECT_EQ(v.type, type);
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{3, 2, 2}));
  vf::test::expectValues(v, values);
}

void roundTripAll(const std::string& dir, bool bigEndian) {
  roundTrip<uint8_t>(dir, "MET_UCHAR", ScalarType::UInt8, false, bigEndian);
  roundTrip<int8_t>(dir, "MET_CHAR", ScalarType::Int8, true, bigEndian);
  roundTrip<uint16_t>(dir, "MET_USHORT", ScalarType::UInt16, false, bigEndian);
  roundTrip<int16_t>(dir, "MET_SHORT", ScalarType::Int16, true, bigEndian);
  roundTrip<uint32_t>(dir, "MET_UINT", ScalarType::UInt32, false, bigEndian);
  roundTrip<int32_t>(dir, "MET_INT", ScalarType::Int32, true, bigEndian);
  // MetaIO's MET_(U)LONG is 4 bytes regardless of the platform's long.
  roundTrip<uint32_t>(dir, "MET_ULONG", ScalarType::UInt32, false, bigEndian);
  roundTrip<int32_t>(dir, "MET_LONG", ScalarType::Int32, true, bigEndian);
  roundTrip<uint64_t>(dir, "MET_ULONG_LONG", ScalarType::UInt64, false, bigEndian);
  roundTrip<int64_t>(dir, "MET_LONG_LONG", ScalarType::Int64, true, bigEndian);
  roundTrip<float>(dir, "MET_FLOAT", ScalarType::Float32, true, bigEndian);
  roundTrip<double>(dir, "MET_DOUBLE", ScalarType::Float64, true, bigEndian);
}

}  // namespace

TEST(MetaImage, EveryElementTypeLittleEndian) { roundTripAll(scratchDir(), false); }

TEST(MetaImage, EveryElementTypeBigEndian) { roundTripAll(scratchDir(), true); }

TEST(MetaImage, ElementByteOrderMSBIsAnAlias) {
  const std::string dir = scratchDir();
  const std::vector<double> values = sampleValues(true);
  writeMha(dir + "/a.mha", header("MET_SHORT", "ElementByteOrderMSB = True\n"),
           encode<int16_t>(values, true));
  vf::test::expectValues(vf::loadMetaImage(dir + "/a.mha", {}), values);
}

TEST(MetaImage, ZlibCompressedWithAndWithoutSize) {
  const std::string dir = scratchDir();
  const std::vector<double> values = sampleValues(true);
  const std::vector<uint8_t> packed = zlibOf(encode<float>(values, false));
  writeMha(dir + "/sized.mha",
           header("MET_FLOAT", "CompressedData = True\nCompressedDataSize = " +
                                   std::to_string(packed.size()) + "\n"),
           packed);
  vf::test::expectValues(vf::loadMetaImage(dir + "/sized.mha", {}), values);
  writeMha(dir + "/unsized.mha", header("MET_FLOAT", "CompressedData = True\n"), packed);
  vf::test::expectValues(vf::loadMetaImage(dir + "/unsized.mha", {}), values);
}

TEST(MetaImage, CompressedBigEndianShorts) {
  const std::string dir = scratchDir();
  const std::vector<double> values = sampleValues(true);
  writeMha(dir + "/a.mha",
           header("MET_SHORT", "BinaryDataByteOrderMSB = True\nCompressedData = True\n"),
           zlibOf(encode<int16_t>(values, true)));
  vf::test::expectValues(vf::loadMetaImage(dir + "/a.mha", {}), values);
}

TEST(MetaImage, MhdWithSeparateRawFileRelativeToHeader) {
  const std::string dir = scratchDir();
  std::filesystem::create_directories(dir + "/hdr/data");
  const std::vector<double> values = sampleValues(false);
  const std::vector<uint8_t> raw = encode<uint16_t>(values, false);
  writeBytes(dir + "/hdr/data/vol.raw", raw.data(), raw.size());
  writeMha(dir + "/hdr/vol.mhd", header("MET_USHORT", "", "data/vol.raw"), {});
  vf::test::expectValues(vf::loadMetaImage(dir + "/hdr/vol.mhd", {}), values);
}

TEST(MetaImage, MhdWithCompressedDataFile) {
  const std::string dir = scratchDir();
  const std::vector<double> values = sampleValues(false);
  const std::vector<uint8_t> packed = zlibOf(encode<uint32_t>(values, false));
  writeBytes(dir + "/vol.zraw", packed.data(), packed.size());
  writeMha(dir + "/vol.mhd", header("MET_UINT", "CompressedData = True\n", "vol.zraw"), {});
  vf::test::expectValues(vf::loadMetaImage(dir + "/vol.mhd", {}), values);
}

TEST(MetaImage, HeaderSizeSkipsBytesOfTheDataFile) {
  const std::string dir = scratchDir();
  std::vector<uint8_t> raw(5, 0xAB);  // a foreign header to skip
  const std::vector<uint8_t> data = uchar12();
  raw.insert(raw.end(), data.begin(), data.end());
  writeBytes(dir + "/vol.raw", raw.data(), raw.size());
  writeMha(dir + "/five.mhd", header("MET_UCHAR", "HeaderSize = 5\n", "vol.raw"), {});
  vf::test::expectValues(vf::loadMetaImage(dir + "/five.mhd", {}), sampleValues(false));
  // -1: the data are the last DimSize x ElementType bytes of the file.
  writeMha(dir + "/tail.mhd", header("MET_UCHAR", "HeaderSize = -1\n", "vol.raw"), {});
  vf::test::expectValues(vf::loadMetaImage(dir + "/tail.mhd", {}), sampleValues(false));
}

namespace {
// The two slices of the uchar samples in the files `first` and `second`,
// named by an ElementDataFile (and the lines after it, for LIST), read back.
void expectTwoSliceFiles(const std::string& first, const std::string& second,
                         const std::string& dataFile, const std::string& listed = "") {
  const std::string dir = scratchDir();
  const std::vector<uint8_t> data = uchar12();
  writeBytes(dir + "/" + first, data.data(), 6);
  writeBytes(dir + "/" + second, data.data() + 6, 6);
  writeMha(dir + "/slices.mhd", header("MET_UCHAR", "", dataFile) + listed, {});
  vf::test::expectValues(vf::loadMetaImage(dir + "/slices.mhd", {}), sampleValues(false));
}
}  // namespace

TEST(MetaImage, ListOfSliceFiles) { expectTwoSliceFiles("s0.raw", "s1.raw", "LIST 2D", "s0.raw\ns1.raw\n"); }

TEST(MetaImage, PatternOfSliceFiles) { expectTwoSliceFiles("slice003.raw", "slice005.raw", "slice%03d.raw 3 5 2"); }

TEST(MetaImage, AsciiData) {
  const std::string dir = scratchDir();
  const std::string text = "-17 -14 -11 -8\n-5 -2 1 4\n7 10 13 16\n";
  writeMha(dir + "/a.mha", header("MET_SHORT", "BinaryData = False\n"),
           std::vector<uint8_t>(text.begin(), text.end()));
  vf::test::expectValues(vf::loadMetaImage(dir + "/a.mha", {}), sampleValues(true));
}

TEST(MetaImage, GeometryFromSpacingOffsetAndTransformMatrix) {
  const std::string dir = scratchDir();
  // Stored rows are axis directions: axis 0 runs along world +y, axis 1
  // along world -x, axis 2 along +z.
  writeMha(dir + "/g.mha",
           header("MET_UCHAR",
                  "ElementSpacing = 0.5 2 3.25\nOffset = 10 -20 30.5\n"
                  "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nAnatomicalOrientation = RAI\n"),
           uchar12());
  const VoxelData v = vf::loadMetaImage(dir + "/g.mha", {});
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(0.5, 2, 3.25));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(10, -20, 30.5));
  EXPECT_EQ(v.direction.col(0), openvdb::math::Vec3d(0, 1, 0));
  EXPECT_EQ(v.direction.col(1), openvdb::math::Vec3d(-1, 0, 0));
  EXPECT_EQ(v.direction.col(2), openvdb::math::Vec3d(0, 0, 1));
}

TEST(MetaImage, GeometryAliasesAndCaseTolerantKeys) {
  const std::string dir = scratchDir();
  writeMha(dir + "/g.mha",
           "objecttype = Image\nndims = 3\ndimsize = 3 2 2\nelementtype = met_uchar\n"
           "ElementSize = 4 5 6\nPosition = 1 2 3\nOrientation = 1 0 0 0 0 1 0 -1 0\n"
           "elementdatafile = local\n",
           uchar12());
  const VoxelData v = vf::loadMetaImage(dir + "/g.mha", {});
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(4, 5, 6));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(1, 2, 3));
  EXPECT_EQ(v.direction.col(1), openvdb::math::Vec3d(0, 0, 1));
  EXPECT_EQ(v.direction.col(2), openvdb::math::Vec3d(0, -1, 0));
  vf::test::expectValues(v, sampleValues(false));
}

TEST(MetaImage, ScaledTransformMatrixMovesIntoSpacing) {
  const std::string dir = scratchDir();
  writeMha(dir + "/g.mha",
           header("MET_UCHAR", "ElementSpacing = 1 1 1\nTransformMatrix = 2 0 0 0 3 0 0 0 1\n"),
           uchar12());
  const VoxelData v = vf::loadMetaImage(dir + "/g.mha", {});
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(2, 3, 1));
  EXPECT_EQ(v.direction, openvdb::math::Mat3d::identity());
}

TEST(MetaImage, RejectsMissingAndInvalidFields) {
  const std::string dir = scratchDir();
  const std::string p = dir + "/bad.mha";
  auto expectBad = [&](const std::string& head, const std::vector<std::string>& fragments) {
    SCOPED_TRACE(head);
    writeMha(p, head, uchar12());
    std::vector<std::string> f = fragments;
    f.push_back("bad.mha");
    expectBadInput([&] { vf::loadMetaImage(p, {}); }, f);
  };
  expectBad("NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", {"DimSize"});
  expectBad("DimSize = 3 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", {"NDims"});
  expectBad("NDims = 3\nDimSize = 3 2 2\nElementDataFile = LOCAL\n", {"ElementType"});
  expectBad("NDims = 3\nDimSize = 3 2 2\nElementType = MET_UCHAR\n", {"ElementDataFile"});
  expectBad("NDims = 2\nDimSize = 3 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
            {"line 1", "NDims", "3-D"});
  expectBad(header("MET_STRING"), {"line 4", "MET_STRING", "element type"});
  expectBad(header("MET_UCHAR", "ElementNumberOfChannels = 3\n"),
            {"line 5", "ElementNumberOfChannels", "single-channel"});
  expectBad(header("MET_UCHAR", "ElementSpacing = 1 x 1\n"), {"line 5", "ElementSpacing", "'x'"});
  expectBad(header("MET_UCHAR", "ElementSpacing = 1 0 1\n"), {"line 5", "positive"});
  expectBad(header("MET_UCHAR", "Offset = 1 2\n"), {"line 5", "Offset", "3 numbers"});
  expectBad(header("MET_UCHAR", "TransformMatrix = 1 0 0 1 0 0 0 0 1\n"), {"singular"});
  expectBad(header("MET_UCHAR", "CompressedData = maybe\n"), {"line 5", "True or False"});
  expectBad(header("MET_UCHAR", "HeaderSize = -7\n"), {"line 5", "HeaderSize"});
  std::string mesh = header("MET_UCHAR");
  mesh.replace(0, std::string("ObjectType = Image").size(), "ObjectType = Mesh");
  expectBad(mesh, {"line 1", "ObjectType", "'Mesh'", "Image"});
  expectBad("NDims = 3\nDimSize = 3 -2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
            {"line 2", "DimSize"});
  expectBad("NDims 3\n" + header("MET_UCHAR"), {"line 1", "Key = Value"});
}

TEST(MetaImage, RejectsAbsurdDimensionsBeforeAllocating) {
  const std::string dir = scratchDir();
  writeMha(dir + "/huge.mha",
           "NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\n"
           "ElementDataFile = LOCAL\n",
           uchar12());
  expectBadInput([&] { vf::loadMetaImage(dir + "/huge.mha", {}); }, {"huge.mha", "too large", "GiB"});
  writeMha(dir + "/zero.mha",
           "NDims = 3\nDimSize = 3 0 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", {});
  expectBadInput([&] { vf::loadMetaImage(dir + "/zero.mha", {}); }, {"zero.mha", "zero"});
}

TEST(MetaImage, RejectsDataThatDisagreesWithTheHeader) {
  const std::string dir = scratchDir();
  std::vector<uint8_t> data = uchar12();
  data.pop_back();
  writeMha(dir + "/short.mha", header("MET_UCHAR"), data);
  expectBadInput([&] { vf::loadMetaImage(dir + "/short.mha", {}); },
                 {"short.mha", "truncated", "11 bytes", "12 bytes"});
  data.resize(20, 0);
  writeMha(dir + "/long.mha", header("MET_UCHAR"), data);
  expectBadInput([&] { vf::loadMetaImage(dir + "/long.mha", {}); },
                 {"long.mha", "mismatch", "20 bytes", "12 bytes"});
  // A 3x2x2 header over a 3x2x3 stream: the inflated size gives it away.
  const std::vector<uint8_t> bigger = zlibOf(std::vector<uint8_t>(18, 7));
  writeMha(dir + "/lying.mha", header("MET_UCHAR", "CompressedData = True\n"), bigger);
  expectBadInput([&] { vf::loadMetaImage(dir + "/lying.mha", {}); },
                 {"lying.mha", "inflates to more than", "12 bytes"});
  writeMha(dir + "/ascii.mha", header("MET_UCHAR", "BinaryData = False\n"),
           std::vector<uint8_t>{'1', ' ', '2'});
  expectBadInput([&] { vf::loadMetaImage(dir + "/ascii.mha", {}); }, {"ascii.mha", "truncated"});
}

TEST(MetaImage, RejectsBrokenCompressedData) {
  const std::string dir = scratchDir();
  std::vector<uint8_t> packed = zlibOf(uchar12());
  std::vector<uint8_t> corrupt = packed;
  for (size_t i = 2; i < corrupt.size(); ++i) corrupt[i] ^= 0x5A;
  writeMha(dir + "/corrupt.mha", header("MET_UCHAR", "CompressedData = True\n"), corrupt);
  expectBadInput([&] { vf::loadMetaImage(dir + "/corrupt.mha", {}); }, {"corrupt.mha", "corrupt"});
  writeMha(dir + "/cut.mha", header("MET_UCHAR", "CompressedData = True\n"),
           std::vector<uint8_t>(packed.begin(), packed.begin() + 6));
  expectBadInput([&] { vf::loadMetaImage(dir + "/cut.mha", {}); }, {"cut.mha", "compressed"});
  writeMha(dir + "/size.mha",
           header("MET_UCHAR", "CompressedData = True\nCompressedDataSize = 9999\n"), packed);
  expectBadInput([&] { vf::loadMetaImage(dir + "/size.mha", {}); },
                 {"size.mha", "truncated", "CompressedDataSize"});
}

TEST(MetaImage, RejectsMissingDataFilesAndBadLists) {
  const std::string dir = scratchDir();
  writeMha(dir + "/a.mhd", header("MET_UCHAR", "", "nowhere.raw"), {});
  expectBadInput([&] { vf::loadMetaImage(dir + "/a.mhd", {}); },
                 {"a.mhd", "header line 5", "nowhere.raw", "not found"});
  writeMha(dir + "/list.mhd", header("MET_UCHAR", "", "LIST") + "only_one.raw\n", {});
  expectBadInput([&] { vf::loadMetaImage(dir + "/list.mhd", {}); },
                 {"list.mhd", "line 5", "1 slice files", "2 slices"});
  writeMha(dir + "/pat.mhd", header("MET_UCHAR", "", "s%s.raw 1 2"), {});
  expectBadInput([&] { vf::loadMetaImage(dir + "/pat.mhd", {}); }, {"pat.mhd", "%d"});
  writeMha(dir + "/hs.mhd", header("MET_UCHAR", "HeaderSize = 999\n", "x.raw"), {});
  const std::vector<uint8_t> data = uchar12();
  writeBytes(dir + "/x.raw", data.data(), data.size());
  expectBadInput([&] { vf::loadMetaImage(dir + "/hs.mhd", {}); }, {"x.raw", "HeaderSize 999", "past"});
}

TEST(MetaImage, RejectsBinaryGarbage) {
  const std::string dir = scratchDir();
  const std::vector<uint8_t> junk{0x00, 0xff, 0x13, 0x37, '\n', 'x'};
  writeBytes(dir + "/junk.mha", junk.data(), junk.size());
  expectBadInput([&] { vf::loadMetaImage(dir + "/junk.mha", {}); }, {"junk.mha", "line 1", "binary"});
}

// The real chest CT. Its header: DimSize 256 256 133, MET_UCHAR, zlib with
// CompressedDataSize, ElementSpacing ~1.40625 1.40625 2.5, Offset 0 360
// 332.5 and a TransformMatrix diag(1, -1, -1) (y and z flipped; the
// off-diagonal terms are ~1e-16 round-off).
TEST(MetaImage, RealLidc2) {
  VF_REQUIRE_SHARED(path, "LIDC2.mha");
  const VoxelData v = vf::loadMetaImage(path, {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{256, 256, 133}));
  EXPECT_EQ(v.type, ScalarType::UInt8);
  EXPECT_NEAR(v.spacing[0], 1.40625, 1e-9);
  EXPECT_NEAR(v.spacing[1], 1.40625, 1e-9);
  EXPECT_NEAR(v.spacing[2], 2.5, 1e-9);
  EXPECT_NEAR(v.origin[0], 0.0, 1e-9);
  EXPECT_NEAR(v.origin[1], 360.0, 1e-9);
  EXPECT_NEAR(v.origin[2], 332.5, 1e-9);
  EXPECT_TRUE(v.direction.eq(openvdb::math::Mat3d(1, 0, 0, 0, -1, 0, 0, 0, -1), 1e-12));
  const auto mm = std::minmax_element(v.values.begin(), v.values.end());
  double sum = 0;
  for (float x : v.values) sum += x;
  std::cout << "[ info     ] LIDC2.mha min " << *mm.first << " max " << *mm.second << " sum "
            << static_cast<uint64_t>(sum) << "\n";
  EXPECT_LT(*mm.first, *mm.second);
  EXPECT_EQ(*mm.first, 0.0f);
  EXPECT_EQ(*mm.second, 255.0f);
  EXPECT_EQ(static_cast<uint64_t>(sum), 61489178u);
  EXPECT_EQ(v.values[128 + 256 * (128 + 256 * 66)], 128.0f);
}
