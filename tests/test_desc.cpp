// .desc loader tests: each writes a description and its raw file (plain,
// gzip or zlib) and checks values, geometry and the one-line errors.
#include <cstring>
#include <fstream>
#include <iterator>

#include <zlib.h>

#include "test_support.h"
#include "volume/loaders/loaders.h"

namespace vf {
namespace {

using test::deflateBytes;
using test::expectBadInput;
using test::scratchDir;
using test::writeBytes;
using test::writeText;

template <typename T>
std::vector<uint8_t> raw(const std::vector<double>& values, Endian order) {
  return test::encodeSamples<T>(values, order == Endian::Big);
}

std::vector<double> ramp(size_t n, double start) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = start + double(i);
  return v;
}


void writeVec(const std::string& path, const std::vector<uint8_t>& bytes) {
  writeBytes(path, bytes.data(), bytes.size());
}

// A valid 3 x 2 x 2 uint8 description to vary.
const char* const kBasic =
    "file: vol.raw\n"
    "dims: 3 2 2\n"
    "type: uint8\n";

std::string setUpBasic(const std::string& dir, const std::string& desc = kBasic) {
  writeVec(dir + "/vol.raw", raw<uint8_t>(ramp(12, 0), Endian::Little));
  writeText(dir + "/vol.desc", desc);
  return dir + "/vol.desc";
}

TEST(Desc, ReadsUint8WithDefaults) {
  auto dir = scratchDir();
  VoxelData v = loadDesc(setUpBasic(dir), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{3, 2, 2}));
  EXPECT_EQ(v.type, ScalarType::UInt8);
  ASSERT_EQ(v.values.size(), 12u);
  for (size_t i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(v.values[i], float(i));
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(1, 1, 1));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(0, 0, 0));
  EXPECT_EQ(v.direction, openvdb::math::Mat3d::identity());
}

TEST(Desc, ReadsSpacingOriginAndHeaderSkip) {
  auto dir = scratchDir();
  auto data = raw<uint8_t>(ramp(12, 100), Endian::Little);
  data.insert(data.begin(), 5, 0xEE);
  writeVec(dir + "/h.raw", data);
  writeText(dir + "/h.desc",
            "file: h.raw\ndims: 3 2 2\ntype: uint8\nspacing: 0.5 1 1.4\n"
            "origin: -10 2.5 3e1\nheader: 5\n");
  VoxelData v = loadDesc(dir + "/h.desc", {});
  EXPECT_FLOAT_EQ(v.values[0], 100.0f);
  EXPECT_FLOAT_EQ(v.values[11], 111.0f);
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(0.5, 1, 1.4));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(-10, 2.5, 30));
}

TEST(Desc, ReadsWideTypesInBothByteOrders) {
  auto dir = scratchDir();
  struct Case {
    const char* name;
    ScalarType type;
    std::vector<uint8_t> (*encode)(const std::vector<double>&, Endian);
    double start;
  };
  const Case cases[] = {
      {"int16", ScalarType::Int16, raw<int16_t>, -6},
      {"uint16", ScalarType::UInt16, raw<uint16_t>, 60000},
      {"int32", ScalarType::Int32, raw<int32_t>, -100000},
      {"uint32", ScalarType::UInt32, raw<uint32_t>, 7},
      {"int64", ScalarType::Int64, raw<int64_t>, -3},
      {"uint64", ScalarType::UInt64, raw<uint64_t>, 9},
      {"float32", ScalarType::Float32, raw<float>, -1.5},
      {"float", ScalarType::Float32, raw<float>, 2.25},
      {"float64", ScalarType::Float64, raw<double>, -7.75},
      {"DOUBLE", ScalarType::Float64, raw<double>, 0.5},
      {"int8", ScalarType::Int8, raw<int8_t>, -6},
  };
  for (const auto& c : cases) {
    for (Endian order : {Endian::Little, Endian::Big}) {
      const char* endian = order == Endian::Little ? "little" : "big";
      SCOPED_TRACE(std::string(c.name) + " " + endian);
      auto values = ramp(12, c.start);
      writeVec(dir + "/w.raw", c.encode(values, order));
      writeText(dir + "/w.desc", std::string("file: w.raw\ndims: 2 3 2\ntype: ") + c.name +
                                     "\nendian: " + endian + "\n");
      VoxelData v = loadDesc(dir + "/w.desc", {});
      EXPECT_EQ(v.type, c.type);
      ASSERT_EQ(v.values.size(), 12u);
      for (size_t i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(v.values[i], float(values[i]));
    }
  }
}

TEST(Desc, ReadsGzipAndZlibCompressedRaw) {
  auto dir = scratchDir();
  auto values = ramp(12, -300);
  auto plain = raw<int16_t>(values, Endian::Big);
  plain.insert(plain.begin(), 4, 0);  // header counts in the inflated bytes
  for (bool gzip : {true, false}) {
    SCOPED_TRACE(gzip ? "gzip" : "zlib");
    writeVec(dir + "/c.raw.z", deflateBytes(plain, gzip));
    writeText(dir + "/c.desc", std::string("file: c.raw.z\ndims: 3 2 2\ntype: int16\n"
                                           "endian: big\nheader: 4\ncompression: ") +
                                   (gzip ? "gzip" : "zlib") + "\n");
    VoxelData v = loadDesc(dir + "/c.desc", {});
    for (size_t i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(v.values[i], float(values[i]));
  }
}

TEST(Desc, KeysAreCaseInsensitiveAndCommentsAndCrlfAreIgnored) {
  auto dir = scratchDir();
  VoxelData v = loadDesc(setUpBasic(dir,
                                    "# a scan\r\n"
                                    "\r\n"
                                    "  FILE :  vol.raw   # beside this file\r\n"
                                    "Dims: 3 2 2\r\n"
                                    "TYPE: UInt8\r\n"
                                    "Endian: BIG  # ignored for one-byte samples\r\n"
                                    "Spacing: 2 2 2\r\n"), {});
  EXPECT_FLOAT_EQ(v.values[5], 5.0f);
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(2, 2, 2));
}

// Relative to the .desc's folder, and confined to its tree unless allowed
// (docs/robustness.md).
TEST(Desc, RawPathIsRelativeToTheDescFolder) {
  auto dir = scratchDir();
  std::filesystem::create_directories(dir + "/meta/data");
  std::filesystem::create_directories(dir + "/data");
  writeVec(dir + "/meta/data/v.raw", raw<uint8_t>(ramp(12, 0), Endian::Little));
  writeVec(dir + "/data/v.raw", raw<uint8_t>(ramp(12, 1), Endian::Little));
  writeText(dir + "/meta/in.desc", "file: data/v.raw\ndims: 3 2 2\ntype: uint8\n");
  EXPECT_FLOAT_EQ(loadDesc(dir + "/meta/in.desc", {}).values[11], 11.0f);
  writeText(dir + "/meta/v.desc", "file: ../data/v.raw\ndims: 3 2 2\ntype: uint8\n");
  expectBadInput([&] { loadDesc(dir + "/meta/v.desc", {}); },
                 {"v.desc", "line 1 (file)", "outside the header's folder", "--allow-outside-data"});
  LoadOptions allow;
  allow.allowOutsideData = true;
  EXPECT_FLOAT_EQ(loadDesc(dir + "/meta/v.desc", allow).values[11], 12.0f);
}

// ---- malformed descriptions ------------------------------------------------

TEST(Desc, MissingRequiredKeysAreNamed) {
  auto dir = scratchDir();
  writeVec(dir + "/vol.raw", raw<uint8_t>(ramp(12, 0), Endian::Little));
  const std::pair<const char*, const char*> cases[] = {
      {"dims: 3 2 2\ntype: uint8\n", "\"file\""},
      {"file: vol.raw\ntype: uint8\n", "\"dims\""},
      {"file: vol.raw\ndims: 3 2 2\n", "\"type\""},
  };
  for (auto [text, key] : cases) {
    writeText(dir + "/m.desc", text);
    expectBadInput([&] { loadDesc(dir + "/m.desc", {}); }, {"m.desc", "missing required key", key});
  }
}

TEST(Desc, EndianIsRequiredForWideTypes) {
  auto dir = scratchDir();
  writeVec(dir + "/e.raw", std::vector<uint8_t>(24));
  writeText(dir + "/e.desc", "file: e.raw\ndims: 3 2 2\ntype: uint16\n");
  expectBadInput([&] { loadDesc(dir + "/e.desc", {}); }, {"e.desc", "\"endian\"", "uint16"});
}

TEST(Desc, UnknownKeyNamesKeyLineAndKnownKeys) {
  auto dir = scratchDir();
  auto path = setUpBasic(dir, std::string(kBasic) + "spaceing: 1 1 1\n");
  expectBadInput([&] { loadDesc(path, {}); },
                 {"vol.desc", "line 4", "unknown key \"spaceing\"", "known keys", "spacing",
                  "compression"});
}

// Each .desc text (with vol.raw beside it) fails to load with its fragments
// and the file's name.
void expectEachBadInput(const std::vector<std::pair<std::string, std::vector<std::string>>>& cases) {
  auto dir = scratchDir();
  for (const auto& [text, fragments] : cases) {
    SCOPED_TRACE(text);
    auto path = setUpBasic(dir, text);
    auto want = fragments;
    want.push_back("vol.desc");
    expectBadInput([&] { loadDesc(path, {}); }, want);
  }
}

TEST(Desc, BadNumbersAreBadInput) {
  expectEachBadInput({
      {"file: vol.raw\ndims: 3 x 2\ntype: uint8\n", {"line 2", "\"x\"", "whole number"}},
      {"file: vol.raw\ndims: 3 2\ntype: uint8\n", {"line 2", "expected 3 values, got 2"}},
      {"file: vol.raw\ndims: 3 -2 2\ntype: uint8\n", {"line 2", "\"-2\""}},
      {"file: vol.raw\ndims: 3 0 2\ntype: uint8\n", {"line 2", "zero"}},
      {std::string(kBasic) + "spacing: 1 1 abc\n", {"line 4", "\"abc\" is not a number"}},
      {std::string(kBasic) + "spacing: 1 0 1\n", {"line 4", "positive"}},
      {std::string(kBasic) + "origin: 1 2 nan\n", {"line 4", "\"nan\""}},
      {std::string(kBasic) + "header: -4\n", {"line 4", "\"-4\""}},
      {std::string(kBasic) + "header: 1.5\n", {"line 4", "\"1.5\""}},
  });
}

TEST(Desc, BadWordsAndLinesAreBadInput) {
  expectEachBadInput({
      {"file: vol.raw\ndims: 3 2 2\ntype: uint12\n", {"line 3", "unknown type \"uint12\""}},
      {std::string(kBasic) + "endian: middle\n", {"line 4", "little or big"}},
      {std::string(kBasic) + "compression: lzma\n", {"line 4", "none, gzip or zlib"}},
      {std::string(kBasic) + "just words\n", {"line 4", "key: value"}},
      {std::string(kBasic) + "type: int8\n", {"line 4", "repeats line 3"}},
      {std::string(kBasic) + "origin:\n", {"line 4", "empty"}},
  });
}

TEST(Desc, AbsurdDimensionsAreRefusedBeforeReading) {
  auto dir = scratchDir();
  auto path = setUpBasic(dir, "file: vol.raw\ndims: 100000 100000 100000\ntype: uint8\n");
  expectBadInput([&] { loadDesc(path, {}); }, {"vol.desc", "line 2", "too large", "GiB"});
}

TEST(Desc, MissingRawFileIsBadInput) {
  auto dir = scratchDir();
  writeText(dir + "/m.desc", "file: nowhere.raw\ndims: 3 2 2\ntype: uint8\n");
  expectBadInput([&] { loadDesc(dir + "/m.desc", {}); }, {"m.desc", "nowhere.raw", "not found"});
}

TEST(Desc, RawFileOfWrongSizeIsBadInput) {
  auto dir = scratchDir();
  writeText(dir + "/s.desc", "file: s.raw\ndims: 3 2 2\ntype: int16\nendian: little\nheader: 2\n");
  writeVec(dir + "/s.raw", std::vector<uint8_t>(20));
  expectBadInput([&] { loadDesc(dir + "/s.desc", {}); },
                 {"s.desc", "s.raw", "too short", "expected 26", "found 20"});
  writeVec(dir + "/s.raw", std::vector<uint8_t>(30));
  expectBadInput([&] { loadDesc(dir + "/s.desc", {}); },
                 {"s.desc", "s.raw", "too long", "expected 26", "found 30"});
}

TEST(Desc, CompressedRawOfWrongSizeIsBadInput) {
  auto dir = scratchDir();
  for (bool gzip : {true, false}) {
    for (size_t size : {size_t(10), size_t(14)}) {
      SCOPED_TRACE(std::string(gzip ? "gzip " : "zlib ") + std::to_string(size));
      writeText(dir + "/z.desc", std::string("file: z.bin\ndims: 3 2 2\ntype: uint8\n"
                                             "compression: ") + (gzip ? "gzip" : "zlib") + "\n");
      writeVec(dir + "/z.bin", deflateBytes(std::vector<uint8_t>(size), gzip));
      // gzip records its size; too long a zlib stream is refused once it
      // passes 12 bytes, before its full size is known.
      const std::string found = gzip || size < 12 ? std::to_string(size) : "more than";
      expectBadInput([&] { loadDesc(dir + "/z.desc", {}); }, {"z.bin", "expected 12 bytes", found});
    }
  }
}

TEST(Desc, TruncatedCompressedRawIsBadInput) {
  auto dir = scratchDir();
  std::vector<uint8_t> plain(4000);
  for (size_t i = 0; i < plain.size(); ++i) plain[i] = uint8_t(i * 7919 % 251);
  for (bool gzip : {true, false}) {
    SCOPED_TRACE(gzip ? "gzip" : "zlib");
    auto packed = deflateBytes(plain, gzip);
    packed.resize(packed.size() / 2);
    writeVec(dir + "/t.bin", packed);
    writeText(dir + "/t.desc", std::string("file: t.bin\ndims: 10 20 20\ntype: uint8\n"
                                           "compression: ") + (gzip ? "gzip" : "zlib") + "\n");
    expectBadInput([&] { loadDesc(dir + "/t.desc", {}); }, {"t.bin", "truncated"});
  }
}

TEST(Desc, CorruptCompressedRawIsBadInput) {
  auto dir = scratchDir();
  writeText(dir + "/z.desc", "file: z.gz\ndims: 3 2 2\ntype: uint8\ncompression: gzip\n");
  writeText(dir + "/z.gz", "definitely not gzip data");
  expectBadInput([&] { loadDesc(dir + "/z.desc", {}); }, {"z.gz", "corrupt"});
  // A damaged body behind an intact gzip header and trailer.
  auto gz = deflateBytes(std::vector<uint8_t>(12, 9), true);
  for (size_t i = 10; i + 8 < gz.size(); ++i) gz[i] ^= 0x5A;
  writeVec(dir + "/z.gz", gz);
  expectBadInput([&] { loadDesc(dir + "/z.desc", {}); }, {"z.gz", "corrupt"});
  writeText(dir + "/z.desc", "file: z.gz\ndims: 3 2 2\ntype: uint8\ncompression: zlib\n");
  writeText(dir + "/z.gz", "definitely not zlib data");
  expectBadInput([&] { loadDesc(dir + "/z.desc", {}); }, {"z.gz", "corrupt"});
}

TEST(Desc, MissingDescFileIsBadInput) {
  auto dir = scratchDir();
  expectBadInput([&] { loadDesc(dir + "/absent.desc", {}); }, {"absent.desc"});
}

// The example in docs/desc-format.md must stay loadable.
TEST(Desc, DocumentedExampleParses) {
  auto dir = scratchDir();
  std::ifstream in(std::string(VF_SOURCE_DIR) + "/docs/desc-format.md");
  ASSERT_TRUE(in) << "docs/desc-format.md missing";
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "```desc\n";
  size_t at = text.find(begin);
  ASSERT_NE(at, std::string::npos) << "no ```desc example block";
  at += begin.size();
  std::string example = text.substr(at, text.find("```", at) - at);
  writeText(dir + "/head.desc", example);
  // The example describes head.raw.gz: 4 x 3 x 2 int16, big endian, gzip,
  // with a 16-byte header.
  auto values = ramp(24, -12);
  auto plain = raw<int16_t>(values, Endian::Big);
  plain.insert(plain.begin(), 16, 0);
  writeVec(dir + "/head.raw.gz", deflateBytes(plain, true));
  VoxelData v = loadDesc(dir + "/head.desc", {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{4, 3, 2}));
  EXPECT_FLOAT_EQ(v.values[23], 11.0f);
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(0.5, 0.5, 1.25));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(-1, -0.75, 0));
}

}  // namespace
}  // namespace vf
