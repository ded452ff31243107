// VTK XML ImageData loader tests: small .vti files built here in every data
// layout (appended raw/base64, inline base64, ascii; zlib blocks with UInt32
// and UInt64 headers; both byte orders), geometry, array choice, pieces,
// malformed files, and the real bonsai/aneurism/LIDC2 scans (LIDC2 checked
// against LIDC2.mha).
#include <zlib.h>

#include <algorithm>
#include <cmath>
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
using Bytes = std::vector<uint8_t>;

std::vector<double> sampleValues(bool isSigned) {
  std::vector<double> v;
  for (int i = 0; i < 12; ++i) v.push_back(isSigned ? i * 5 - 23 : i * 9 + 2);
  return v;
}

template <typename T>
Bytes encode(const std::vector<double>& values, bool bigEndian) {
  return vf::test::encodeSamples<T>(values, bigEndian);
}

std::string base64(const Bytes& b) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < b.size(); i += 3) {
    uint32_t v = uint32_t(b[i]) << 16;
    if (i + 1 < b.size()) v |= uint32_t(b[i + 1]) << 8;
    if (i + 2 < b.size()) v |= b[i + 2];
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < b.size() ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < b.size() ? abc[v & 63] : '=';
  }
  return out;
}

struct Layout {
  bool header64 = false;
  bool zlib = false;
  bool bigEndian = false;
  size_t blockSize = 5;  // tiny, so arrays span several blocks
};

void putWord(Bytes& out, uint64_t v, const Layout& l) {
  const int n = l.header64 ? 8 : 4;
  for (int i = 0; i < n; ++i) {
    const int shift = 8 * (l.bigEndian ? n - 1 - i : i);
    out.push_back(static_cast<uint8_t>(v >> shift));
  }
}

Bytes zlibOf(const uint8_t* p, size_t n) { return vf::test::deflateBytes(Bytes(p, p + n), false); }

// VTK's binary layout of one array, split into header and payload because
// inline base64 encodes the two separately when compressed.
struct Packed {
  Bytes header, payload;
  Bytes joined() const {
    Bytes all = header;
    all.insert(all.end(), payload.begin(), payload.end());
    return all;
  }
};

Packed pack(const Bytes& raw, const Layout& l) {
  Packed p;
  if (!l.zlib) {
    putWord(p.header, raw.size(), l);
    p.payload = raw;
    return p;
  }
  const size_t blocks = (raw.size() + l.blockSize - 1) / l.blockSize;
  putWord(p.header, blocks, l);
  putWord(p.header, l.blockSize, l);
  putWord(p.header, raw.size() % l.blockSize, l);
  for (size_t b = 0; b < blocks; ++b) {
    const size_t n = std::min(l.blockSize, raw.size() - b * l.blockSize);
    const Bytes z = zlibOf(raw.data() + b * l.blockSize, n);
    putWord(p.header, z.size(), l);
    p.payload.insert(p.payload.end(), z.begin(), z.end());
  }
  return p;
}

std::string vtkFileTag(const Layout& l, const std::string& extra = "") {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" ") +
         "byte_order=\"" + (l.bigEndian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" +
         (l.header64 ? "UInt64" : "UInt32") + "\"" +
         (l.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") + extra + ">\n";
}

std::string imageOpen(const std::string& extent = "0 2 0 1 0 1",
                      const std::string& geometry = "Origin=\"0 0 0\" Spacing=\"1 1 1\"") {
  return "  <ImageData WholeExtent=\"" + extent + "\" " + geometry + ">\n  <Piece Extent=\"" +
         extent + "\">\n    <PointData Scalars=\"v\">\n";
}

const char* kImageClose = "    </PointData>\n  </Piece>\n  </ImageData>\n";

std::string write(const std::string& path, const std::string& text, const Bytes& tail = {},
                  const std::string& after = "") {
  Bytes all(text.begin(), text.end());
  all.insert(all.end(), tail.begin(), tail.end());
  all.insert(all.end(), after.begin(), after.end());
  writeBytes(path, all.data(), all.size());
  return path;
}

// One array "v" stored appended raw.
std::string appendedFile(const std::string& path, const std::string& type, const Bytes& raw,
                         const Layout& l) {
  const std::string xml = vtkFileTag(l) + imageOpen() + "      <DataArray type=\"" + type +
                          "\" Name=\"v\" format=\"appended\" offset=\"0\"/>\n" + kImageClose +
                          "  <AppendedData encoding=\"raw\">\n   _";
  return write(path, xml, pack(raw, l).joined(), "\n  </AppendedData>\n</VTKFile>\n");
}

// One array "v" stored inline; separateStreams mimics VTK's two base64
// streams (header, then blocks) for compressed data.
std::string binaryFile(const std::string& path, const std::string& type, const Bytes& raw,
                       const Layout& l, bool separateStreams) {
  const Packed p = pack(raw, l);
  std::string text = separateStreams ? base64(p.header) + base64(p.payload) : base64(p.joined());
  for (size_t i = 40; i < text.size(); i += 41) text.insert(i, "\n        ");  // line breaks
  const std::string xml = vtkFileTag(l) + imageOpen() + "      <DataArray type=\"" + type +
                          "\" Name=\"v\" format=\"binary\">\n        " + text +
                          "\n      </DataArray>\n" + kImageClose + "</VTKFile>\n";
  return write(path, xml);
}

template <typename T>
void roundTrip(const std::string& dir, const char* type, ScalarType st, bool isSigned,
               const Layout& l) {
  SCOPED_TRACE(std::string(type) + (l.bigEndian ? " BE" : " LE") + (l.zlib ? " zlib" : "") +
               (l.header64 ? " UInt64" : " UInt32"));
  const std::vector<double> values = sampleValues(isSigned);
  const Bytes raw = encode<T>(values, l.bigEndian);
  const VoxelData a = vf::loadVti(appendedFile(dir + "/" + type + "_a.vti", type, raw, l), {});
  EXPECT_EQ(a.type, st);
  EXPECT_EQ(a.dims, (std::array<size_t, 3>{3, 2, 2}));
  vf::test::expectValues(a, values);
  vf::test::expectValues(vf::loadVti(binaryFile(dir + "/" + type + "_b.vti", type, raw, l, true), {}), values);
  vf::test::expectValues(vf::loadVti(binaryFile(dir + "/" + type + "_c.vti", type, raw, l, false), {}), values);
}

void roundTripAll(const Layout& l) {
  const std::string dir = scratchDir();
  roundTrip<int8_t>(dir, "Int8", ScalarType::Int8, true, l);
  roundTrip<uint8_t>(dir, "UInt8", ScalarType::UInt8, false, l);
  roundTrip<int16_t>(dir, "Int16", ScalarType::Int16, true, l);
  roundTrip<uint16_t>(dir, "UInt16", ScalarType::UInt16, false, l);
  roundTrip<int32_t>(dir, "Int32", ScalarType::Int32, true, l);
  roundTrip<uint32_t>(dir, "UInt32", ScalarType::UInt32, false, l);
  roundTrip<int64_t>(dir, "Int64", ScalarType::Int64, true, l);
  roundTrip<uint64_t>(dir, "UInt64", ScalarType::UInt64, false, l);
  roundTrip<float>(dir, "Float32", ScalarType::Float32, true, l);
  roundTrip<double>(dir, "Float64", ScalarType::Float64, true, l);
}

Bytes uint8Raw() { return encode<uint8_t>(sampleValues(false), false); }

}  // namespace

TEST(Vti, EveryTypeUncompressedUInt32Header) { roundTripAll(Layout{}); }

TEST(Vti, EveryTypeUncompressedUInt64HeaderBigEndian) {
  Layout l;
  l.header64 = true;
  l.bigEndian = true;
  roundTripAll(l);
}

TEST(Vti, EveryTypeZlibUInt32Header) {
  Layout l;
  l.zlib = true;
  roundTripAll(l);
}

TEST(Vti, EveryTypeZlibUInt64HeaderBigEndian) {
  Layout l;
  l.zlib = true;
  l.header64 = true;
  l.bigEndian = true;
  roundTripAll(l);
}

TEST(Vti, ZlibWithFullLastBlockAndOneBlock) {
  const std::string dir = scratchDir();
  Layout l;
  l.zlib = true;
  l.blockSize = 6;  // 12 bytes: two full blocks, lastblocksize written as 0
  vf::test::expectValues(vf::loadVti(appendedFile(dir + "/a.vti", "UInt8", uint8Raw(), l), {}),
               sampleValues(false));
  l.blockSize = 32768;
  l.header64 = true;
  vf::test::expectValues(vf::loadVti(appendedFile(dir + "/b.vti", "UInt8", uint8Raw(), l), {}),
               sampleValues(false));
  // Blocks holding whole samples (decoded block by block) and blocks that
  // split samples (joined first).
  const std::vector<double> values = sampleValues(true);
  for (size_t blockSize : {8, 12, 7, 3}) {
    SCOPED_TRACE(blockSize);
    l.blockSize = blockSize;
    vf::test::expectValues(
        vf::loadVti(appendedFile(dir + "/c.vti", "Float32", encode<float>(values, false), l), {}),
        values);
  }
}

TEST(Vti, AppendedRawBlobMayHoldAnyBytes) {
  const std::string dir = scratchDir();
  // Bytes that would break an XML parser: '<', '&', NUL, and a fake tag.
  const std::string nasty("<&\0]]></VTKFile>", 16);
  std::vector<double> values;
  for (int i = 0; i < 12; ++i) values.push_back(static_cast<uint8_t>(nasty[i % 16]));
  vf::test::expectValues(
      vf::loadVti(appendedFile(dir + "/a.vti", "UInt8", encode<uint8_t>(values, false), Layout{}), {}),
      values);
}

TEST(Vti, AppendedArraysFoundByOffset) {
  const std::string dir = scratchDir();
  const Layout l;
  const Bytes first = pack(Bytes(12, 99), l).joined();
  Bytes blob = first;
  const Bytes second = pack(uint8Raw(), l).joined();
  blob.insert(blob.end(), second.begin(), second.end());
  const std::string xml =
      vtkFileTag(l) + imageOpen() +
      "      <DataArray type=\"UInt8\" Name=\"other\" format=\"appended\" offset=\"0\"/>\n"
      "      <DataArray type=\"UInt8\" Name=\"v\" format=\"appended\" offset=\"" +
      std::to_string(first.size()) + "\"/>\n" + kImageClose +
      "  <AppendedData encoding=\"raw\">\n   _";
  vf::test::expectValues(vf::loadVti(write(dir + "/a.vti", xml, blob, "\n</AppendedData></VTKFile>"), {}),
               sampleValues(false));
}

TEST(Vti, AppendedBase64) {
  const std::string dir = scratchDir();
  Layout l;
  l.zlib = true;
  const Packed p = pack(encode<int16_t>(sampleValues(true), false), l);
  const std::string text = base64(p.header) + base64(p.payload);
  const std::string xml = vtkFileTag(l) + imageOpen() +
                          "      <DataArray type=\"Int16\" Name=\"v\" format=\"appended\" "
                          "offset=\"0\"/>\n" +
                          kImageClose + "  <AppendedData encoding=\"base64\">\n   _" + text +
                          "\n  </AppendedData>\n</VTKFile>\n";
  vf::test::expectValues(vf::loadVti(write(dir + "/a.vti", xml), {}), sampleValues(true));
}

TEST(Vti, AsciiFormat) {
  const std::string dir = scratchDir();
  const std::string xml = vtkFileTag(Layout{}) + imageOpen() +
                          "      <DataArray type=\"Float32\" Name=\"v\" format=\"ascii\">\n"
                          "        -23 -18 -13 -8 -3 2\n        7 12 17 22 27 32\n"
                          "      </DataArray>\n" +
                          kImageClose + "</VTKFile>\n";
  vf::test::expectValues(vf::loadVti(write(dir + "/a.vti", xml), {}), sampleValues(true));
}

TEST(Vti, GeometryFromOriginSpacingDirectionAndExtent) {
  const std::string dir = scratchDir();
  const Layout l;
  const std::string xml =
      vtkFileTag(l) +
      imageOpen("2 4 -1 0 10 11",
                "Origin=\"1 2 3\" Spacing=\"0.5 2 4\" Direction=\"0 -1 0 1 0 0 0 0 1\"") +
      "      <DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">" +
      base64(pack(uint8Raw(), l).joined()) + "</DataArray>\n" + kImageClose + "</VTKFile>\n";
  const VoxelData v = vf::loadVti(write(dir + "/g.vti", xml), {});
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{3, 2, 2}));
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(0.5, 2, 4));
  // Row-major Direction: its columns are the axis directions.
  EXPECT_EQ(v.direction.col(0), openvdb::math::Vec3d(0, 1, 0));
  EXPECT_EQ(v.direction.col(1), openvdb::math::Vec3d(-1, 0, 0));
  // Voxel (0,0,0) is extent index (2,-1,10): Origin + D * (1, -2, 40).
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(1 + 2, 2 + 1, 3 + 40));
  vf::test::expectValues(v, sampleValues(false));
}

TEST(Vti, ActiveScalarsChosenElseFirstSingleComponent) {
  const std::string dir = scratchDir();
  const Layout l;
  const std::string vec = base64(pack(Bytes(36, 1), l).joined());
  const std::string other = base64(pack(Bytes(12, 5), l).joined());
  const std::string mine = base64(pack(uint8Raw(), l).joined());
  auto file = [&](const std::string& scalars, const std::string& arrays) {
    return vtkFileTag(l) +
           "  <ImageData WholeExtent=\"0 2 0 1 0 1\">\n  <Piece Extent=\"0 2 0 1 0 1\">\n"
           "    <PointData" +
           scalars + ">\n" + arrays + kImageClose + "</VTKFile>\n";
  };
  const std::string arrays =
      "<DataArray type=\"UInt8\" Name=\"vec\" NumberOfComponents=\"3\" format=\"binary\">" + vec +
      "</DataArray>\n<DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">" + mine +
      "</DataArray>\n<DataArray type=\"UInt8\" Name=\"w\" format=\"binary\">" + other +
      "</DataArray>\n";
  vf::test::expectValues(vf::loadVti(write(dir + "/a.vti", file("", arrays)), {}), sampleValues(false));
  const VoxelData w = vf::loadVti(write(dir + "/b.vti", file(" Scalars=\"w\"", arrays)), {});
  EXPECT_EQ(w.values, std::vector<float>(12, 5.0f));
  expectBadInput([&] { vf::loadVti(write(dir + "/c.vti", file(" Scalars=\"vec\"", arrays)), {}); },
                 {"c.vti", "Name=\"vec\"", "3 components", "single-component"});
  expectBadInput([&] { vf::loadVti(write(dir + "/d.vti", file(" Scalars=\"nope\"", arrays)), {}); },
                 {"d.vti", "<PointData>", "'nope'"});
}

TEST(Vti, PiecesAssembledIntoWholeExtent) {
  const std::string dir = scratchDir();
  const Layout l;
  // Split the 3x2x2 volume at z: slice z=0 in one piece, z=1 in the other.
  const Bytes raw = uint8Raw();
  const Bytes lo(raw.begin(), raw.begin() + 6), hi(raw.begin() + 6, raw.end());
  auto piece = [&](const std::string& extent, const Bytes& data) {
    return "  <Piece Extent=\"" + extent +
           "\">\n    <PointData Scalars=\"v\">\n      <DataArray type=\"UInt8\" Name=\"v\" "
           "format=\"binary\">" +
           base64(pack(data, l).joined()) + "</DataArray>\n    </PointData>\n  </Piece>\n";
  };
  const std::string head = vtkFileTag(l) + "  <ImageData WholeExtent=\"0 2 0 1 0 1\">\n";
  const std::string tail = "  </ImageData>\n</VTKFile>\n";
  const std::string xml = head + piece("0 2 0 1 1 1", hi) + piece("0 -1 0 -1 0 -1", {}) +
                          piece("0 2 0 1 0 0", lo) + tail;
  vf::test::expectValues(vf::loadVti(write(dir + "/p.vti", xml), {}), sampleValues(false));
  expectBadInput(
      [&] { vf::loadVti(write(dir + "/gap.vti", head + piece("0 2 0 1 0 0", lo) + tail), {}); },
      {"gap.vti", "<ImageData>", "6 voxels"});
  expectBadInput(
      [&] {
        vf::loadVti(write(dir + "/over.vti",
                          head + piece("0 2 0 1 0 0", lo) + piece("0 2 0 1 0 0", lo) + tail), {});
      },
      {"over.vti", "overlaps"});
}

TEST(Vti, RejectsUnsupportedFiles) {
  const std::string dir = scratchDir();
  const Layout l;
  const std::string good = "<DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">" +
                           base64(pack(uint8Raw(), l).joined()) + "</DataArray>\n";
  auto expectBad = [&](const std::string& xml, const std::vector<std::string>& fragments) {
    write(dir + "/bad.vti", xml);
    std::vector<std::string> f = fragments;
    f.push_back("bad.vti");
    expectBadInput([&] { vf::loadVti(dir + "/bad.vti", {}); }, f);
  };
  // A file whose ImageData holds just the DataArray `array`.
  auto withArray = [&](const std::string& array) {
    return vtkFileTag(l) + imageOpen() + array + kImageClose + "</VTKFile>";
  };
  const std::string body = imageOpen() + good + kImageClose + "</VTKFile>\n";
  expectBad("<VTKFile type=\"PolyData\">\n</VTKFile>\n", {"<VTKFile>", "PolyData", "ImageData"});
  expectBad(vtkFileTag(l, " compressor=\"vtkLZ4DataCompressor\"") + body,
            {"line 2", "vtkLZ4DataCompressor", "not supported"});
  std::string tag = vtkFileTag(l);
  tag.replace(tag.find("UInt32"), 6, "UInt16");
  expectBad(tag + body, {"header_type", "UInt16"});
  expectBad(vtkFileTag(l) + "<ImageData>\n<Piece/></ImageData></VTKFile>",
            {"<ImageData>", "WholeExtent"});
  expectBad(withArray("<DataArray type=\"String\" Name=\"v\" format=\"ascii\">a</DataArray>"),
            {"Name=\"v\"", "'String'"});
  expectBad(withArray("<DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">AAAA#AAA</DataArray>"),
            {"line 6", "invalid base64", "'#'"});
  expectBad(withArray("<DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">DAAAAAEC=AAA</DataArray>"),
            {"invalid base64", "'='"});
  expectBad(withArray("<DataArray type=\"UInt8\" Name=\"v\" format=\"ascii\">1 2 x</DataArray>"),
            {"Name=\"v\"", "not a number"});
  expectBad(withArray("<DataArray type=\"UInt8\" Name=\"v\" format=\"weird\"/>"),
            {"format", "'weird'"});
  expectBad(vtkFileTag(l) +
                "<ImageData WholeExtent=\"0 2 0 1 0 1\"><Piece Extent=\"0 2 0 1 0 1\">"
                "<CellData><DataArray type=\"UInt8\" Name=\"c\" format=\"ascii\">1"
                "</DataArray></CellData></Piece></ImageData></VTKFile>",
            {"<Piece>", "CellData"});
  expectBad(vtkFileTag(l) + imageOpen() + good + "</PointData>\n</ImageData>\n", {"invalid XML"});
  expectBad(
      vtkFileTag(l) + imageOpen("0 99999 0 99999 0 99999") + good + kImageClose + "</VTKFile>",
      {"too large", "GiB"});
  expectBad(vtkFileTag(l) + imageOpen("0 2 5 1 0 1") + good + kImageClose + "</VTKFile>",
            {"WholeExtent is empty along axis 1"});
}

TEST(Vti, RejectsLyingOrTruncatedData) {
  const std::string dir = scratchDir();
  Layout l;
  // Uncompressed header claiming 13 bytes for a 12-voxel UInt8 array.
  Bytes raw = uint8Raw();
  Bytes lying;
  putWord(lying, 13, l);
  lying.insert(lying.end(), raw.begin(), raw.end());
  lying.push_back(0);
  const std::string head = vtkFileTag(l) + imageOpen() +
                           "      <DataArray type=\"UInt8\" Name=\"v\" format=\"appended\" "
                           "offset=\"OFF\"/>\n" +
                           kImageClose + "  <AppendedData encoding=\"raw\">\n   _";
  auto at = [&](const std::string& off) {
    std::string s = head;
    return s.replace(s.find("OFF"), 3, off);
  };
  expectBadInput([&] { vf::loadVti(write(dir + "/a.vti", at("0"), lying), {}); },
                 {"a.vti", "Name=\"v\"", "line 6", "13 bytes", "12 bytes"});
  // Offset beyond the blob.
  expectBadInput([&] { vf::loadVti(write(dir + "/b.vti", at("500"), pack(raw, l).joined()), {}); },
                 {"b.vti", "offset 500", "past the end"});
  // Truncated uncompressed payload.
  Bytes cut = pack(raw, l).joined();
  cut.resize(cut.size() - 3);
  expectBadInput([&] { vf::loadVti(write(dir + "/c.vti", at("0"), cut), {}); }, {"c.vti", "truncated"});
  // Appended data without the '_' marker.
  expectBadInput([&] { vf::loadVti(write(dir + "/m.vti", head.substr(0, head.size() - 1), raw), {}); },
                 {"m.vti", "'_' marker"});

  l.zlib = true;
  const std::string zhead = vtkFileTag(l) + head.substr(vtkFileTag(Layout{}).size());
  std::string zxml = zhead;
  zxml.replace(zxml.find("OFF"), 3, "0");
  auto expectZ = [&](const std::string& name, const Bytes& blob,
                     const std::vector<std::string>& fragments) {
    write(dir + "/" + name, zxml, blob);
    expectBadInput([&] { vf::loadVti(dir + "/" + name, {}); }, fragments);
  };
  // Header words (UInt32, little-endian): nblocks at byte 0, blocksize at
  // 4, lastblocksize at 8, compressed sizes from 12. 12 bytes in blocks of 5
  // give [3, 5, 2, ...].
  const Packed p = pack(raw, l);
  Bytes twoBlocks = p.joined();
  twoBlocks[0] = 2;  // 2 blocks: 5 + 2 = 7 bytes, not 12
  expectZ("d.vti", twoBlocks, {"d.vti", "Name=\"v\"", "do not add up", "12 bytes"});
  Bytes lastTooBig = p.joined();
  lastTooBig[8] = 3;  // 5 + 5 + 3 = 13 bytes
  expectZ("e.vti", lastTooBig, {"e.vti", "do not add up", "13"});
  Bytes longer = p.joined();
  longer[12] = 200;  // first block claims 200 compressed bytes
  expectZ("f.vti", longer, {"f.vti", "truncated", "block sizes add up"});
  Bytes corrupt = p.joined();
  for (size_t i = p.header.size() + 2; i < corrupt.size(); ++i) corrupt[i] ^= 0x5A;
  expectZ("g.vti", corrupt, {"g.vti", "corrupt", "block 1 of 3", "Name=\"v\""});
  // Block 1 really holds 6 bytes where the header promises 5.
  const Bytes six = zlibOf(raw.data(), 6);
  Bytes blob;
  for (int i = 0; i < 12; ++i) blob.push_back(p.header[i]);
  putWord(blob, six.size(), l);
  for (size_t i = 16; i < p.header.size(); ++i) blob.push_back(p.header[i]);
  blob.insert(blob.end(), six.begin(), six.end());
  const size_t firstSize = p.header[12];
  blob.insert(blob.end(), p.payload.begin() + static_cast<std::ptrdiff_t>(firstSize),
              p.payload.end());
  expectZ("i.vti", blob, {"i.vti", "block 1 of 3", "more than the 5 bytes"});
  Bytes absurd = p.joined();
  absurd[3] = 0x7f;  // about two billion blocks
  expectZ("h.vti", absurd, {"h.vti", "blocks", "room"});
}

namespace {

struct Stats {
  float min = 0, max = 0;
  uint64_t sum = 0, nonzero = 0;
};

Stats statsOf(const VoxelData& v, const std::string& name) {
  Stats s;
  const auto mm = std::minmax_element(v.values.begin(), v.values.end());
  s.min = *mm.first;
  s.max = *mm.second;
  for (float x : v.values) {
    s.sum += static_cast<uint64_t>(x);
    s.nonzero += x != 0.0f;
  }
  std::cout << "[ info     ] " << name << ": " << v.dims[0] << "x" << v.dims[1] << "x" << v.dims[2]
            << " " << vf::scalarName(v.type) << " min " << s.min << " max " << s.max << " sum "
            << s.sum << " nonzero " << s.nonzero << "\n";
  return s;
}

// A real 256^3 uint8 scan on the unit grid, using the type's whole range,
// with the checksums of its samples.
void expectCube256(const VoxelData& v, const std::string& name, uint64_t sum, uint64_t nonzero) {
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{256, 256, 256}));
  EXPECT_EQ(v.type, ScalarType::UInt8);
  EXPECT_EQ(v.spacing, openvdb::math::Vec3d(1, 1, 1));
  EXPECT_EQ(v.origin, openvdb::math::Vec3d(0, 0, 0));
  EXPECT_EQ(v.direction, openvdb::math::Mat3d::identity());
  const Stats s = statsOf(v, name);
  EXPECT_LT(s.min, s.max);
  EXPECT_EQ(s.min, 0.0f);
  EXPECT_EQ(s.max, 255.0f);
  EXPECT_EQ(s.sum, sum);
  EXPECT_EQ(s.nonzero, nonzero);
}

}  // namespace

TEST(Vti, RealBonsai) {
  VF_REQUIRE_SHARED(path, "bonsai.vti");
  const VoxelData v = vf::loadVti(path, {});
  // The sum was also checked independently with Python's zlib.
  expectCube256(v, "bonsai.vti", 230038784u, 3412818u);
  EXPECT_EQ(v.values[0], 40.0f);
  EXPECT_EQ(v.values[128 + 256 * (128 + 256 * 128)], 13.0f);
}

TEST(Vti, RealAneurism) {
  VF_REQUIRE_SHARED(path, "aneurism.vti");
  const VoxelData v = vf::loadVti(path, {});
  expectCube256(v, "aneurism.vti", 17938365u, 168948u);  // nonzero: about 1% of the voxels, vessels only
}

// LIDC2.vti (inline base64, zlib) states Origin 0 0 0 and no Direction;
// LIDC2.mha states Offset 0 360 332.5 and TransformMatrix diag(1,-1,-1).
// Measured: the two sample arrays are identical index for index, so the
// files agree on grid, spacing and values but NOT on world placement: the
// VTI (vtk.js's export) dropped the MHA's orientation and offset. Mapping
// through both stated index->world transforms gives a mirrored image in y
// and z (only ~72% of voxels agree, mostly background), which this test
// records so that a loader change in either direction would show up.
TEST(Vti, RealLidc2MatchesMetaImage) {
  VF_REQUIRE_SHARED(vtiPath, "LIDC2.vti");
  VF_REQUIRE_SHARED(mhaPath, "LIDC2.mha");
  const VoxelData a = vf::loadVti(vtiPath, {});
  const VoxelData b = vf::loadMetaImage(mhaPath, {});
  EXPECT_EQ(a.dims, (std::array<size_t, 3>{256, 256, 133}));
  EXPECT_EQ(a.type, ScalarType::UInt8);
  EXPECT_EQ(a.spacing, openvdb::math::Vec3d(1.40625, 1.40625, 2.5));
  EXPECT_EQ(a.origin, openvdb::math::Vec3d(0, 0, 0));
  EXPECT_EQ(a.direction, openvdb::math::Mat3d::identity());
  const Stats s = statsOf(a, "LIDC2.vti");
  EXPECT_EQ(s.min, 0.0f);
  EXPECT_EQ(s.max, 255.0f);
  EXPECT_EQ(s.sum, 61489178u);
  EXPECT_EQ(s.nonzero, 1428286u);

  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.type, b.type);
  EXPECT_TRUE(a.spacing.eq(b.spacing, 1e-9));
  EXPECT_TRUE(a.values == b.values) << "LIDC2.vti and LIDC2.mha differ voxel for voxel";

  // The stated world transforms differ by a flip of y and z.
  EXPECT_TRUE(b.direction.eq(openvdb::math::Mat3d(1, 0, 0, 0, -1, 0, 0, 0, -1), 1e-12));
  EXPECT_TRUE(b.origin.eq(openvdb::math::Vec3d(0, 360, 332.5), 1e-9));
  size_t agree = 0, compared = 0;
  for (size_t k = 0; k < a.dims[2]; k += 4)
    for (size_t j = 0; j < a.dims[1]; j += 4)
      for (size_t i = 0; i < a.dims[0]; i += 4) {
        const openvdb::math::Vec3d world =
            a.origin + a.direction * openvdb::math::Vec3d(i * a.spacing[0], j * a.spacing[1],
                                                          k * a.spacing[2]);
        const openvdb::math::Vec3d local = b.direction.transpose() * (world - b.origin);
        const long bi = std::lround(local[0] / b.spacing[0]);
        const long bj = std::lround(local[1] / b.spacing[1]);
        const long bk = std::lround(local[2] / b.spacing[2]);
        if (bi < 0 || bj < 0 || bk < 0 || bi >= 256 || bj >= 256 || bk >= 133) continue;
        ++compared;
        agree += a.values[i + 256 * (j + 256 * k)] ==
                 b.values[static_cast<size_t>(bi) +
                          256 * (static_cast<size_t>(bj) + 256 * static_cast<size_t>(bk))];
      }
  std::cout << "[ info     ] LIDC2 vti vs mha, same world point: " << agree << " of " << compared
            << " sampled voxels agree (headers disagree on orientation)\n";
  EXPECT_LT(agree, compared * 9 / 10);
}
