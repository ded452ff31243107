// NRRD loader: round trips for every scalar type, encoding and file layout
// (attached, detached, lists, patterns), geometry from every field that
// carries it, and one-line errors for malformed files.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "test_support.h"
#include "volume/loaders/loaders.h"

namespace vf {
namespace {

using test::appendBytes;
using test::expectBadInput;
using test::scratchDir;
using test::writeBytes;
using test::writeText;

using Bytes = std::vector<uint8_t>;

template <typename T>
Bytes encode(const std::vector<T>& values, bool bigEndian) {
  return test::encodeSamples<T>(values, bigEndian);
}

Bytes gzipBytes(const Bytes& data) { return test::deflateBytes(data, true); }

Bytes zlibBytes(const Bytes& data) { return test::deflateBytes(data, false); }

// An attached .nrrd: header lines, the blank line, then the data bytes.
std::string writeNrrd(const std::string& name, const std::string& headerLines,
                      const Bytes& data = {}) {
  std::string path = scratchDir() + "/" + name;
  writeText(path, "NRRD0004\n" + headerLines + "\n");
  appendBytes(path, data.data(), data.size());
  return path;
}

// A detached header dir/name (the magic line, then `lines`) and its data
// file dir/dataFile holding `data`; returns the header's path.
std::string writeNhdr(const std::string& dir, const std::string& name, const std::string& lines,
                      const std::string& dataFile, const Bytes& data) {
  writeBytes(dir + "/" + dataFile, data.data(), data.size());
  writeText(dir + "/" + name, "NRRD0004\n" + lines);
  return dir + "/" + name;
}

std::string fields(const std::string& type, const std::string& encoding,
                   const std::string& endian = "little", const std::string& sizes = "2 3 4") {
  std::string s = "type: " + type + "\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding +
                  "\n";
  if (!endian.empty()) s += "endian: " + endian + "\n";
  return s;
}

// Extremes of integer types, fractions for floating ones, 24 values (2x3x4).
template <typename T>
std::vector<T> sampleValues() {
  std::vector<T> v(24);
  for (size_t i = 0; i < v.size(); ++i) {
    if constexpr (std::is_floating_point_v<T>) v[i] = static_cast<T>(i * 0.5 - 3.25);
    else v[i] = static_cast<T>(std::is_signed_v<T> ? int(i) - 10 : int(i) * 3);
  }
  if constexpr (!std::is_floating_point_v<T>) {
    v[0] = std::numeric_limits<T>::lowest();
    v[1] = std::numeric_limits<T>::max();
  }
  return v;
}

template <typename T>
void expectValues(const VoxelData& v, const std::vector<T>& expected) {
  ASSERT_EQ(v.values.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(v.values[i], static_cast<float>(expected[i])) << "sample " << i;
}

template <typename T>
void roundTrip(const std::string& typeName, ScalarType type, bool bigEndian) {
  SCOPED_TRACE(typeName + (bigEndian ? " big" : " little"));
  auto values = sampleValues<T>();
  std::string path = writeNrrd("v.nrrd", fields(typeName, "raw", bigEndian ? "big" : "little"),
                               encode(values, bigEndian));
  VoxelData v = loadNrrd(path, {});
  EXPECT_EQ(v.type, type);
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{2, 3, 4}));
  EXPECT_EQ(v.source, path);
  expectValues(v, values);
}

void roundTripEveryType(bool bigEndian) {
  roundTrip<uint8_t>("uint8", ScalarType::UInt8, bigEndian);
  roundTrip<int8_t>("int8", ScalarType::Int8, bigEndian);
  roundTrip<uint16_t>("uint16", ScalarType::UInt16, bigEndian);
  roundTrip<int16_t>("int16", ScalarType::Int16, bigEndian);
  roundTrip<uint32_t>("uint32", ScalarType::UInt32, bigEndian);
  roundTrip<int32_t>("int32", ScalarType::Int32, bigEndian);
  roundTrip<uint64_t>("uint64", ScalarType::UInt64, bigEndian);
  roundTrip<int64_t>("int64", ScalarType::Int64, bigEndian);
  roundTrip<float>("float", ScalarType::Float32, bigEndian);
  roundTrip<double>("double", ScalarType::Float64, bigEndian);
}

void expectNear(const openvdb::math::Vec3d& a, const openvdb::math::Vec3d& b) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << "component " << i;
}

// ------------------------------------------------------------- round trips

TEST(Nrrd, RawLittleEndianRoundTripsEveryType) { roundTripEveryType(false); }

TEST(Nrrd, RawBigEndianRoundTripsEveryType) { roundTripEveryType(true); }

TEST(Nrrd, AcceptsTeemTypeSpellings) {
  const std::vector<std::pair<std::string, ScalarType>> spellings = {
      {"uchar", ScalarType::UInt8},          {"unsigned char", ScalarType::UInt8},
      {"uint8_t", ScalarType::UInt8},        {"signed char", ScalarType::Int8},
      {"int8_t", ScalarType::Int8},          {"short", ScalarType::Int16},
      {"signed short", ScalarType::Int16},   {"short int", ScalarType::Int16},
      {"signed short int", ScalarType::Int16}, {"int16_t", ScalarType::Int16},
      {"ushort", ScalarType::UInt16},        {"unsigned  short", ScalarType::UInt16},
      {"unsigned short int", ScalarType::UInt16}, {"uint16_t", ScalarType::UInt16},
      {"int", ScalarType::Int32},            {"signed int", ScalarType::Int32},
      {"int32_t", ScalarType::Int32},        {"uint", ScalarType::UInt32},
      {"unsigned int", ScalarType::UInt32},  {"uint32_t", ScalarType::UInt32},
      {"longlong", ScalarType::Int64},       {"long long", ScalarType::Int64},
      {"long long int", ScalarType::Int64},  {"signed long long", ScalarType::Int64},
      {"signed long long int", ScalarType::Int64}, {"int64_t", ScalarType::Int64},
      {"ulonglong", ScalarType::UInt64},     {"unsigned long long", ScalarType::UInt64},
      {"unsigned long long int", ScalarType::UInt64}, {"uint64_t", ScalarType::UInt64},
      {"Float", ScalarType::Float32},        {"DOUBLE", ScalarType::Float64}};
  for (const auto& [name, type] : spellings) {
    SCOPED_TRACE(name);
    // One voxel holding 7, written as the type's little-endian bytes.
    Bytes data(scalarSize(type), 0);
    if (type == ScalarType::Float32) data = encode<float>({7.0f}, false);
    else if (type == ScalarType::Float64) data = encode<double>({7.0}, false);
    else data[0] = 7;
    VoxelData v = loadNrrd(writeNrrd("t.nrrd", fields(name, "raw", "little", "1 1 1"), data), {});
    EXPECT_EQ(v.type, type);
    ASSERT_EQ(v.values.size(), 1u);
    EXPECT_EQ(v.values[0], 7.0f);
  }
}

TEST(Nrrd, SingleByteTypesNeedNoEndian) {
  auto values = sampleValues<uint8_t>();
  VoxelData v = loadNrrd(writeNrrd("u8.nrrd", fields("uchar", "raw", ""), values), {});
  expectValues(v, values);
}

TEST(Nrrd, GzipRoundTrip) {
  auto values = sampleValues<int16_t>();
  VoxelData v = loadNrrd(
      writeNrrd("g.nrrd", fields("short", "gzip", "big"), gzipBytes(encode(values, true))), {});
  EXPECT_EQ(v.type, ScalarType::Int16);
  expectValues(v, values);

  auto floats = sampleValues<float>();
  expectValues(loadNrrd(writeNrrd("gz.nrrd", fields("float", "gz"),
                                  gzipBytes(encode(floats, false))), {}),
               floats);
}

TEST(Nrrd, GzipByteSkipCountsDecompressedBytes) {
  auto values = sampleValues<uint16_t>();
  Bytes data(5, 0xee);
  Bytes encoded = encode(values, false);
  data.insert(data.end(), encoded.begin(), encoded.end());
  VoxelData v = loadNrrd(
      writeNrrd("skip.nrrd", fields("ushort", "gzip") + "byte skip: 5\n", gzipBytes(data)), {});
  expectValues(v, values);
}

TEST(Nrrd, ZlibStreamLabelledGzipIsRead) {
  auto values = sampleValues<int32_t>();
  VoxelData v =
      loadNrrd(writeNrrd("z.nrrd", fields("int", "gzip"), zlibBytes(encode(values, false))), {});
  expectValues(v, values);
}

TEST(Nrrd, AsciiRoundTrip) {
  std::string text = "-3.25 -2.75\n-2.25e0, -1.75 +0.5 1e1\n";
  for (int i = 6; i < 24; ++i) text += std::to_string(i) + (i % 5 ? " " : "\n");
  for (const char* enc : {"ascii", "text", "txt"}) {
    SCOPED_TRACE(enc);
    VoxelData v = loadNrrd(writeNrrd("a.nrrd", fields("float", enc, ""),
                                     Bytes(text.begin(), text.end())), {});
    ASSERT_EQ(v.values.size(), 24u);
    EXPECT_EQ(v.values[0], -3.25f);
    EXPECT_EQ(v.values[2], -2.25f);
    EXPECT_EQ(v.values[4], 0.5f);
    EXPECT_EQ(v.values[5], 10.0f);
    EXPECT_EQ(v.values[23], 23.0f);
  }
  std::string ints;
  for (int i = 0; i < 24; ++i) ints += std::to_string(i * 1000 - 12000) + "\n";
  VoxelData v = loadNrrd(writeNrrd("i.nrrd", fields("short", "ascii", ""),
                                   Bytes(ints.begin(), ints.end())), {});
  EXPECT_EQ(v.type, ScalarType::Int16);
  EXPECT_EQ(v.values[0], -12000.0f);
  EXPECT_EQ(v.values[23], 11000.0f);
}

TEST(Nrrd, HexRoundTrip) {
  auto values = sampleValues<uint16_t>();
  std::string hex;
  const char* digits = "0123456789abcdef";
  for (uint8_t b : encode(values, true)) {
    hex += digits[b >> 4];
    hex += digits[b & 15];
    hex += hex.size() % 20 == 0 ? "\n" : "";
  }
  VoxelData v = loadNrrd(writeNrrd("h.nrrd", fields("uint16", "hex", "big"),
                                   Bytes(hex.begin(), hex.end())), {});
  expectValues(v, values);
}

// ------------------------------------------------------------- file layouts

TEST(Nrrd, DetachedHeaderWithRelativeDataFileLineAndByteSkip) {
  std::string dir = scratchDir();
  std::filesystem::create_directories(dir + "/data");
  auto values = sampleValues<int16_t>();
  std::string preamble = "first line\nsecond line\n1234567";  // 2 lines, then 7 bytes
  Bytes raw(preamble.begin(), preamble.end());
  Bytes encoded = encode(values, true);
  raw.insert(raw.end(), encoded.begin(), encoded.end());
  writeBytes(dir + "/data/vol.raw", raw.data(), raw.size());
  writeText(dir + "/vol.nhdr", "NRRD0005\n" + fields("int16", "raw", "big") +
                                   "datafile: data/vol.raw\nline skip: 2\nbyte skip: 7\n");
  VoxelData v = loadNrrd(dir + "/vol.nhdr", {});
  EXPECT_EQ(v.source, dir + "/vol.nhdr");
  expectValues(v, values);

  // The "data file" spelling with gzip data, and a trailing blank line.
  const std::string gz = writeNhdr(dir, "gz.nhdr", fields("short", "gzip") + "data file: data/vol.raw.gz\n\n",
                                   "data/vol.raw.gz", gzipBytes(encode(values, false)));
  expectValues(loadNrrd(gz, {}), values);
}

TEST(Nrrd, ByteSkipMinusOneReadsTheEndOfTheFile) {
  std::string dir = scratchDir();
  auto values = sampleValues<float>();
  Bytes raw(100, 0xab);
  Bytes encoded = encode(values, false);
  raw.insert(raw.end(), encoded.begin(), encoded.end());
  const std::string tail =
      writeNhdr(dir, "tail.nhdr", fields("float", "raw") + "data file: tail.raw\nbyte skip: -1\n", "tail.raw", raw);
  expectValues(loadNrrd(tail, {}), values);
}

TEST(Nrrd, DataFileListAndPattern) {
  std::string dir = scratchDir();
  auto values = sampleValues<uint16_t>();
  Bytes all = encode(values, false);
  std::string list;
  for (int z = 0; z < 4; ++z) {  // one 2x3 slice of 12 bytes per file
    std::string name = "slice" + std::string(z < 10 ? "0" : "") + std::to_string(z + 1) + ".raw";
    writeBytes(dir + "/" + name, all.data() + z * 12, 12);
    list += name + "\n";
  }
  writeText(dir + "/list.nhdr",
            "NRRD0004\n" + fields("ushort", "raw") + "data file: LIST\n" + list);
  expectValues(loadNrrd(dir + "/list.nhdr", {}), values);

  writeText(dir + "/pattern.nhdr",
            "NRRD0004\n" + fields("ushort", "raw") + "data file: slice%02d.raw 1 4 1 2\n");
  expectValues(loadNrrd(dir + "/pattern.nhdr", {}), values);
}

TEST(Nrrd, FourDimensionalWithLeadingUnitAxis) {
  auto values = sampleValues<float>();
  VoxelData v = loadNrrd(writeNrrd(
      "4d.nrrd",
      "type: float\ndimension: 4\nsizes: 1 2 3 4\nencoding: raw\nendian: little\n"
      "kinds: scalar domain domain domain\nspace: RAS\n"
      "space directions: none (2,0,0) (0,3,0) (0,0,4)\n",
      encode(values, false)), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{2, 3, 4}));
  expectNear(v.spacing, {2, 3, 4});
  expectValues(v, values);
}

TEST(Nrrd, CommentsKeyValuesAndHarmlessFieldsAreIgnored) {
  auto values = sampleValues<uint8_t>();
  std::string header =
      "# a comment\r\ncontent: test volume\r\nkinds: domain domain domain\r\n"
      "labels: \"x\" \"y\" \"z\"\r\nunits: \"mm\" \"mm\" \"mm\"\r\ncenterings: cell cell cell\r\n"
      "min: 0\r\nmax: 255\r\nold min: 0\r\noldmax: 1\r\nthicknesses: 1 1 1\r\n"
      "sample units: HU\r\nspace units: \"mm\" \"mm\" \"mm\"\r\nspace dimension: 3\r\n"
      "measurement frame: (1,0,0) (0,1,0) (0,0,1)\r\nmodality:=CT\r\nITK:meta:=1\r\n"
      "number: 24\r\ntype: uchar\r\ndimension: 3\r\nsizes: 2 3 4\r\nencoding: raw\r\n";
  std::string path = scratchDir() + "/c.nrrd";
  writeText(path, "NRRD0005\r\n" + header + "\r\n");
  appendBytes(path, values.data(), values.size());
  expectValues(loadNrrd(path, {}), values);
}

// ------------------------------------------------------------- geometry

TEST(Nrrd, SpaceDirectionsGiveSpacingRotationAndOrigin) {
  const double pi = 3.14159265358979323846;
  const double c = std::cos(pi / 6), s = std::sin(pi / 6);
  char dirs[200];
  std::snprintf(dirs, sizeof dirs,
                "space directions: (%.17g,%.17g,0) ( %.17g , %.17g , 0 ) (0,0,3)\n",
                0.5 * c, 0.5 * s, -2 * s, 2 * c);
  VoxelData v = loadNrrd(writeNrrd(
      "geo.nrrd",
      fields("uchar", "raw", "") + "space: left-posterior-superior\n" + dirs +
          "space origin: (10, -20, 30.5)\n",
      Bytes(24, 1)), {});
  expectNear(v.spacing, {0.5, 2.0, 3.0});
  expectNear(v.origin, {10, -20, 30.5});
  expectNear(v.direction.col(0), {c, s, 0});
  expectNear(v.direction.col(1), {-s, c, 0});
  expectNear(v.direction.col(2), {0, 0, 1});
}

TEST(Nrrd, SpacingsAndAxisMinsWithoutSpace) {
  VoxelData v = loadNrrd(writeNrrd(
      "ax.nrrd",
      fields("uchar", "raw", "") + "spacings: 0.5 nan -2\naxis mins: 1 2 3\n"
                                   "centerings: cell node cell\n",
      Bytes(24, 1)), {});
  expectNear(v.spacing, {0.5, 1.0, 2.0});  // nan: unknown, so unit spacing
  // Cell-centred samples sit half a voxel in from axis min; node samples on it.
  expectNear(v.origin, {1.25, 2.0, 2.0});
  expectNear(v.direction.col(2), {0, 0, -1});  // negative spacing runs backwards
  expectNear(v.direction.col(0), {1, 0, 0});
}

TEST(Nrrd, AxisMinsAndMaxsGiveSpacing) {
  VoxelData v = loadNrrd(writeNrrd(
      "mm.nrrd",
      fields("uchar", "raw", "") +
          "axis mins: 0 0 0\naxis maxs: 1 3 8\ncenterings: cell cell node\n",
      Bytes(24, 1)), {});
  expectNear(v.spacing, {0.5, 1.0, 8.0 / 3.0});
  expectNear(v.origin, {0.25, 0.5, 0.0});
}

TEST(Nrrd, MissingSpacingIsUnit) {
  VoxelData v = loadNrrd(writeNrrd("unit.nrrd", fields("uchar", "raw", ""), Bytes(24, 1)), {});
  expectNear(v.spacing, {1, 1, 1});
  expectNear(v.origin, {0, 0, 0});
  EXPECT_EQ(v.direction, openvdb::math::Mat3d::identity());
}

// ------------------------------------------------------------- malformed input

TEST(Nrrd, TruncatedRawData) {
  std::string path = writeNrrd("short.nrrd", fields("int16", "raw"), Bytes(40, 0));
  expectBadInput([&] { loadNrrd(path, {}); },
                 {"short.nrrd", "truncated", "expected 48 bytes", "found 40"});
}

TEST(Nrrd, LyingSizes) {
  std::string raw = writeNrrd("lie.nrrd", fields("uchar", "raw", "", "4 4 4"), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(raw, {}); }, {"lie.nrrd", "truncated", "expected 64", "found 24"});
  std::string gz = writeNrrd("liegz.nrrd", fields("uchar", "gzip", "", "4 4 4"),
                             gzipBytes(Bytes(24, 0)));
  expectBadInput([&] { loadNrrd(gz, {}); }, {"liegz.nrrd", "inflates to 24 bytes", "64"});
}

// A tiny file claiming a near-limit volume must fail on the data, not on memory.
TEST(Nrrd, LyingHugeSizesFailBeforeAllocating) {
  const std::string sizes = "1000 1000 2000";
  std::string raw = writeNrrd("bigraw.nrrd", fields("uchar", "raw", "", sizes), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(raw, {}); }, {"bigraw.nrrd", "truncated", "expected 2000000000"});
  std::string gz = writeNrrd("biggz.nrrd", fields("double", "gzip", "little", sizes),
                             gzipBytes(Bytes(24, 0)));
  expectBadInput([&] { loadNrrd(gz, {}); }, {"biggz.nrrd", "truncated", "16000000000"});
  std::string text = "1 2 3\n";
  std::string ascii = writeNrrd("bigtxt.nrrd", fields("float", "ascii", "", sizes),
                                Bytes(text.begin(), text.end()));
  expectBadInput([&] { loadNrrd(ascii, {}); }, {"bigtxt.nrrd", "ends after 3 of"});
}

TEST(Nrrd, TruncatedGzip) {
  Bytes gz = gzipBytes(encode(sampleValues<double>(), false));
  gz.resize(gz.size() / 2);
  std::string path = writeNrrd("cut.nrrd", fields("double", "gzip"), gz);
  expectBadInput([&] { loadNrrd(path, {}); }, {"cut.nrrd", "ends early", "truncated"});
}

TEST(Nrrd, CorruptGzip) {
  Bytes gz = gzipBytes(encode(sampleValues<double>(), false));
  Bytes badBlock = gz;
  badBlock[10] = 0x07;  // first deflate block: final, with the reserved block type 3
  std::string path = writeNrrd("bad.nrrd", fields("double", "gzip"), badBlock);
  expectBadInput([&] { loadNrrd(path, {}); }, {"bad.nrrd", "corrupt compressed data"});

  Bytes badCrc = gz;
  badCrc[badCrc.size() - 6] ^= 0xff;  // inside the CRC-32 trailer
  path = writeNrrd("crc.nrrd", fields("double", "gzip"), badCrc);
  expectBadInput([&] { loadNrrd(path, {}); }, {"crc.nrrd", "corrupt compressed data"});

  path = writeNrrd("plain.nrrd", fields("double", "gzip"), Bytes(192, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"plain.nrrd", "does not start with a gzip header"});
}

TEST(Nrrd, AbsurdSizesAreRefusedBeforeAllocating) {
  std::string path =
      writeNrrd("huge.nrrd", fields("uchar", "raw", "", "100000 100000 100000"), Bytes(8, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"huge.nrrd", "line 4", "too large", "GiB"});
}

TEST(Nrrd, UnknownOrUnsupportedType) {
  std::string path = writeNrrd("q.nrrd", fields("quaternion", "raw"), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"q.nrrd", "line 2", "unknown type", "quaternion"});
  path = writeNrrd("b.nrrd", fields("block", "raw") + "block size: 4\n", Bytes(96, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"b.nrrd", "line 2", "block"});
}

TEST(Nrrd, UnknownOrUnsupportedEncoding) {
  std::string path = writeNrrd("e.nrrd", fields("uchar", "lzma", ""), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"e.nrrd", "line 5", "unknown encoding", "lzma"});
  path = writeNrrd("bz.nrrd", fields("uchar", "bzip2", ""), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"bz.nrrd", "unsupported encoding", "bzip2"});
}

TEST(Nrrd, MissingMagic) {
  std::string path = scratchDir() + "/nomagic.nrrd";
  writeText(path, fields("uchar", "raw", "") + "\n" + std::string(24, 'x'));
  expectBadInput([&] { loadNrrd(path, {}); }, {"nomagic.nrrd", "not an NRRD file", "line 1"});
  writeText(path, "NRRD0009\n" + fields("uchar", "raw", "") + "\n" + std::string(24, 'x'));
  expectBadInput([&] { loadNrrd(path, {}); }, {"nomagic.nrrd", "unsupported NRRD version"});
}

TEST(Nrrd, MissingDataFile) {
  std::string dir = scratchDir();
  writeText(dir + "/lost.nhdr",
            "NRRD0004\n" + fields("uchar", "raw", "") + "data file: nothere.raw\n");
  expectBadInput([&] { loadNrrd(dir + "/lost.nhdr", {}); },
                 {"lost.nhdr", "line 6", "nothere.raw", "not found"});
  writeText(dir + "/pat.nhdr",
            "NRRD0004\n" + fields("uchar", "raw", "") + "data file: s%03d.raw 0 3 1\n");
  expectBadInput([&] { loadNrrd(dir + "/pat.nhdr", {}); }, {"pat.nhdr", "s000.raw", "not found"});
  expectBadInput([&] { loadNrrd(dir + "/absent.nhdr", {}); }, {"absent.nhdr", "not found"});
}

TEST(Nrrd, MissingRequiredFields) {
  const std::string all[] = {"type: uchar", "dimension: 3", "sizes: 2 3 4", "encoding: raw"};
  const std::string names[] = {"type", "dimension", "sizes", "encoding"};
  for (int skip = 0; skip < 4; ++skip) {
    SCOPED_TRACE(names[skip]);
    std::string header;
    for (int i = 0; i < 4; ++i)
      if (i != skip) header += all[i] + "\n";
    std::string path = writeNrrd("req.nrrd", header, Bytes(24, 0));
    expectBadInput([&] { loadNrrd(path, {}); }, {"req.nrrd", "lacks", "\"" + names[skip] + "\""});
  }
  std::string path = writeNrrd("endian.nrrd", fields("short", "raw", ""), Bytes(48, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"endian.nrrd", "endian", "int16"});
}

TEST(Nrrd, BadSizesAndDimensions) {
  std::string path = writeNrrd("n.nrrd", fields("uchar", "raw", "", "2 3"), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); },
                 {"n.nrrd", "line 4", "sizes has 2 values", "dimension is 3"});
  path = writeNrrd("x.nrrd", fields("uchar", "raw", "", "2 x 4"), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"x.nrrd", "line 4", "\"x\"", "not a positive integer"});
  path = writeNrrd("zero.nrrd", fields("uchar", "raw", "", "2 0 4"), Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"zero.nrrd", "\"0\""});
  path = writeNrrd("d2.nrrd", "type: uchar\ndimension: 2\nsizes: 4 6\nencoding: raw\n",
                   Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"d2.nrrd", "line 3", "dimension 2", "3D scalar"});
  path = writeNrrd("rgb.nrrd", "type: uchar\ndimension: 4\nsizes: 3 2 3 4\nencoding: raw\n",
                   Bytes(72, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"rgb.nrrd", "line 4", "scalar volumes"});
  path = writeNrrd("kind.nrrd", fields("uchar", "raw", "") + "kinds: RGB-color domain domain\n",
                   Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"kind.nrrd", "line 6", "RGB-color"});
}

TEST(Nrrd, AsciiProblems) {
  std::string path =
      writeNrrd("few.nrrd", fields("float", "ascii", ""), Bytes{'1', ' ', '2', '\n'});
  expectBadInput([&] { loadNrrd(path, {}); }, {"few.nrrd", "ends after 2 of 24 values"});
  std::string filler;
  for (int i = 0; i < 18; ++i) filler += " 7";
  std::string text = "1 2 3\n4 five 6\n" + filler + "\n";
  path = writeNrrd("word.nrrd", fields("float", "ascii", ""), Bytes(text.begin(), text.end()));
  expectBadInput([&] { loadNrrd(path, {}); }, {"word.nrrd", "line 8", "\"five\"", "not a valid"});
  text = "1 2 300 " + filler + " 1 2 3\n";
  path = writeNrrd("range.nrrd", fields("uchar", "ascii", ""), Bytes(text.begin(), text.end()));
  expectBadInput([&] { loadNrrd(path, {}); }, {"range.nrrd", "\"300\"", "uint8"});
}

TEST(Nrrd, HeaderProblems) {
  std::string path =
      writeNrrd("unk.nrrd", fields("uchar", "raw", "") + "colour: red\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"unk.nrrd", "line 6", "unknown NRRD field", "colour"});
  path = writeNrrd("dup.nrrd", fields("uchar", "raw", "") + "type: short\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"dup.nrrd", "line 6", "given twice", "line 2"});
  path = writeNrrd("junk.nrrd", fields("uchar", "raw", "") + "just words\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"junk.nrrd", "line 6", "field: value"});
  path = writeNrrd("gzskip.nrrd", fields("uchar", "gzip", "") + "byte skip: -1\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"gzskip.nrrd", "line 6", "raw encoding"});
  std::string noBlank = scratchDir() + "/noblank.nrrd";
  writeText(noBlank, "NRRD0004\n" + fields("uchar", "raw", ""));
  expectBadInput([&] { loadNrrd(noBlank, {}); }, {"noblank.nrrd", "no data"});
}

TEST(Nrrd, GeometryProblems) {
  std::string path = writeNrrd(
      "none.nrrd", fields("uchar", "raw", "") + "space directions: none (1,0,0) (0,1,0)\n",
      Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"none.nrrd", "line 6", "axis 0", "none"});
  path = writeNrrd(
      "flat.nrrd", fields("uchar", "raw", "") + "space directions: (1,0,0) (2,0,0) (0,0,1)\n",
      Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"flat.nrrd", "not linearly independent"});
  path = writeNrrd("vec2.nrrd",
                   fields("uchar", "raw", "") + "space directions: (1,0) (0,1,0) (0,0,1)\n",
                   Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"vec2.nrrd", "2 components"});
  path = writeNrrd("both.nrrd",
                   fields("uchar", "raw", "") + "spacings: 1 1 1\n"
                                                "space directions: (1,0,0) (0,1,0) (0,0,1)\n",
                   Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"both.nrrd", "only one"});
  path = writeNrrd("sp.nrrd", fields("uchar", "raw", "") + "space: sideways\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"sp.nrrd", "unknown space", "sideways"});
  path = writeNrrd("z.nrrd", fields("uchar", "raw", "") + "spacings: 1 0 1\n", Bytes(24, 0));
  expectBadInput([&] { loadNrrd(path, {}); }, {"z.nrrd", "line 6", "zero"});
}

// Randomly damaged headers must only ever produce one-line BadInput errors.
TEST(Nrrd, DamagedHeadersFailCleanly) {
  const std::string seed =
      "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 3 4\nencoding: raw\nendian: little\n"
      "space: RAS\nspace directions: (1,0,0) (0,2,0) (0,0,3)\nspace origin: (1,2,3)\n"
      "axis mins: 0 0 0\ncenterings: cell node cell\n\n" + std::string(48, 'a');
  const std::string alphabet = "0123456789-+.,()%: \n#=eEnL";
  std::string path = scratchDir() + "/damaged.nrrd";
  uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int iter = 0; iter < 400; ++iter) {
    std::string s = seed;
    for (int m = 0; m < 3; ++m) {
      size_t pos = (next() >> 8) % s.size();
      if (next() & 1) s[pos] = alphabet[(next() >> 8) % alphabet.size()];
      else s.erase(pos, 1);
    }
    writeText(path, s);
    try {
      loadNrrd(path, {});
    } catch (const Error& e) {
      ASSERT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vf
