// NRRD reader (teem's format, magic NRRD0001..NRRD0005). Reads 3D scalar
// volumes (and 4D ones whose first axis has size 1, or is the "list" of label
// layers of a 3D Slicer .seg.nrrd, one layer read) from attached .nrrd files
// and detached .nhdr headers, whose data may be one file, a LIST of files or a
// printf-style "%d" pattern of files. Encodings: raw, gzip (and zlib-wrapped
// data labelled gzip), ascii and hex; bzip2 and zrl are refused. Geometry
// comes from "space directions"/"space origin" or, for files without a space,
// from "spacings" and "axis mins"/"axis maxs" with their centerings.
//
// World coordinates are those of the file's own "space" (e.g. LPS for most
// DICOM-derived files, RAS for others): directions and origin are stored as
// given, never converted to another convention.
//
// The header, geometry and detached-file list are read by nrrd_header.cpp,
// nrrd_geometry.cpp and nrrd_data_files.cpp; this file decodes the four
// encodings and assembles the volume; "key:=value" pairs become its metadata.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/nrrd_internal.h"

namespace vf {

namespace nrrd {

namespace {

struct Chunk {
  const uint8_t* data;
  size_t size;
  std::string file;       // names the data in messages
  size_t fileOffset = 0;  // where `data` starts in that file, so messages
  size_t firstLine = 1;   // can give positions in the file, not the chunk
};

size_t skipLines(const Chunk& c, const Layout& l) {
  size_t pos = 0;
  for (long long n = 0; n < l.lineSkip; ++n) {
    const void* nl = pos < c.size ? std::memchr(c.data + pos, '\n', c.size - pos) : nullptr;
    if (!nl)
      badInput(c.file, "line skip " + std::to_string(l.lineSkip) +
                           " goes past the end of the data (only " + std::to_string(n) +
                           " lines)");
    pos = static_cast<size_t>(static_cast<const uint8_t*>(nl) - c.data) + 1;
  }
  return pos;
}

// Chunks write through LazySamples (voxel_data.h): nothing is allocated
// before the first chunk's data has proved to be there.
struct Output {
  LazySamples samples;
  size_t offset;
  float* get() { return samples.at(offset); }
};

[[noreturn]] void truncated(const Chunk& c, const Layout& l, size_t expected, size_t found,
                            const std::string& what) {
  badInput(c.file, "data is truncated: expected " + std::to_string(expected) + " bytes of " +
                       scalarName(l.type) + " " + what + ", found " + std::to_string(found));
}

void decodeRaw(const Chunk& c, size_t start, const Layout& l, size_t count, Output out) {
  const size_t need = count * scalarSize(l.type);
  const size_t avail = c.size - start;
  if (l.byteSkip == -1) {
    if (avail < need) truncated(c, l, need, avail, "raw data at the end of the file");
    start = c.size - need;
  } else {
    const size_t skip = static_cast<size_t>(l.byteSkip);
    if (skip > avail)
      badInput(c.file, "byte skip " + std::to_string(skip) + " goes past the end of the data (" +
                           std::to_string(avail) + " bytes)");
    if (avail - skip < need) truncated(c, l, need, avail - skip, "raw data");
    start += skip;
  }
  decodeSamples(c.data + start, count, l.type, l.endian, out.get());
}

// Teem writes gzip; a few writers label a bare zlib stream "gzip", which is
// unambiguous to recognise, so read that too.
bool looksZlib(const uint8_t* d, size_t n) {
  return n >= 2 && (d[0] & 0x0f) == 8 && (d[0] >> 4) <= 7 && ((d[0] << 8) | d[1]) % 31 == 0;
}

// For compressed data the byte skip counts decompressed bytes (teem's rule).
void decodeGzip(const Chunk& c, size_t start, const Layout& l, size_t count, Output out) {
  const uint8_t* d = c.data + start;
  const size_t n = c.size - start;
  const bool gzip = looksGzipped(d, n);
  if (!gzip && !looksZlib(d, n))
    badInput(c.file, n == 0 ? std::string("gzip data is missing (file ends after the header)")
                            : "encoding is gzip but the data does not start with a gzip header");
  const size_t skip = static_cast<size_t>(l.byteSkip);
  const size_t need = count * scalarSize(l.type);
  auto bytes = inflateStream(c.file, d, n, skip + need, gzip);
  decodeSamples(bytes.data() + skip, count, l.type, l.endian, out.get());
}

// Integer files hold integers; a fraction or out-of-range value means a wrong header.
bool fitsType(double v, ScalarType t) {
  if (!isInteger(t)) return true;
  auto range = integerRange(t);
  return v == std::floor(v) && v >= range[0] && v <= range[1];
}

bool asciiSeparator(char ch) { return std::isspace(static_cast<unsigned char>(ch)) || ch == ','; }

// Counts values up to `count` so too few of them fail before allocation.
size_t countAsciiValues(const Chunk& c, size_t i, size_t count) {
  const char* s = reinterpret_cast<const char*>(c.data);
  size_t found = 0;
  while (found < count) {
    while (i < c.size && asciiSeparator(s[i])) ++i;
    if (i >= c.size) break;
    ++found;
    while (i < c.size && !asciiSeparator(s[i])) ++i;
  }
  return found;
}

void decodeAscii(const Chunk& c, size_t start, const Layout& l, size_t count, Output out) {
  const char* s = reinterpret_cast<const char*>(c.data);
  size_t i = std::min(c.size, start + static_cast<size_t>(l.byteSkip));
  size_t found = countAsciiValues(c, i, count);
  if (found < count)
    badInput(c.file, "ascii data ends after " + std::to_string(found) + " of " +
                         std::to_string(count) + " values");
  size_t line = c.firstLine + static_cast<size_t>(std::count(s, s + i, '\n'));
  float* dest = out.get();
  for (size_t k = 0; k < count; ++k) {
    while (asciiSeparator(s[i])) line += s[i++] == '\n';
    size_t end = i;
    while (end < c.size && !asciiSeparator(s[end])) ++end;
    std::string_view token(s + i, end - i);
    double v = 0;
    if (!parseDouble(token, v) || !fitsType(v, l.type))
      badInput(c.file, "data line " + std::to_string(line) + ": value " + std::to_string(k + 1) +
                           " " + quoteText(token, '"') + " is not a valid " +
                           scalarName(l.type) + " number");
    dest[k] = static_cast<float>(v);
    i = end;
  }
}

int hexDigit(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ch >= 'a' && ch <= 'f' ? ch - 'a' + 10 : -1;
}

void decodeHex(const Chunk& c, size_t start, const Layout& l, size_t count, Output out) {
  const size_t need = count * scalarSize(l.type);
  const size_t from = std::min(c.size, start + static_cast<size_t>(l.byteSkip));
  checkStoredSize(c.file, c.size - from, minStoredBytes(Storage::Hex, need),
                  std::to_string(need) + " bytes of " + scalarName(l.type) + " hex data");
  std::vector<uint8_t> bytes;
  bytes.reserve(need);
  int pending = -1;
  for (size_t i = start + static_cast<size_t>(l.byteSkip); i < c.size && bytes.size() < need; ++i) {
    char ch = static_cast<char>(c.data[i]);
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    int d = hexDigit(ch);
    if (d < 0)
      badInput(c.file, "hex data has the non-hex character " + quoteText(std::string(1, ch), '"') +
                           " at byte " + std::to_string(c.fileOffset + i));
    if (pending < 0) pending = d;
    else { bytes.push_back(static_cast<uint8_t>(pending * 16 + d)); pending = -1; }
  }
  if (bytes.size() < need) truncated(c, l, need, bytes.size(), "hex data");
  decodeSamples(bytes.data(), count, l.type, l.endian, out.get());
}

void decodeChunk(const Chunk& c, const Layout& l, size_t count, Output out) {
  size_t start = skipLines(c, l);
  switch (l.encoding) {
    case Encoding::Raw: return decodeRaw(c, start, l, count, out);
    case Encoding::Gzip: return decodeGzip(c, start, l, count, out);
    case Encoding::Ascii: return decodeAscii(c, start, l, count, out);
    case Encoding::Hex: return decodeHex(c, start, l, count, out);
  }
}

}  // namespace

void readSamples(const Header& h, const Layout& l, const DataFiles& files,
                 std::vector<float>& values, size_t total) {
  if (files.paths.empty()) {
    size_t off = *h.dataOffset;
    Chunk attached{h.bytes.data() + off, h.bytes.size() - off, h.path, off,
                   static_cast<size_t>(h.lastLine) + 1};
    decodeChunk(attached, l, total, Output{{values, total, attached.file, h.limits}, 0});
    return;
  }
  const size_t perFile = total / files.paths.size();
  for (size_t i = 0; i < files.paths.size(); ++i) {
    auto bytes = readFileBytes(files.paths[i], h.limits);
    decodeChunk({bytes.data(), bytes.size(), files.paths[i], 0, 1}, l, perFile,
                Output{{values, total, h.path, h.limits}, i * perFile});
  }
}

namespace {

// The label layer to read: a layered segmentation (Layout::layers > 1) needs
// one chosen when it has several; any file has its layer 0.
int chooseLayer(const Header& h, const Layout& l, int wanted) {
  const uint64_t n = l.layers;
  const std::string range = "0.." + std::to_string(n - 1);
  if (wanted < 0) {
    if (n == 1) return 0;
    badInput(h.path, "a layered segmentation with " + std::to_string(n) +
                         " layers: choose one with layer = " + range);
  }
  if (static_cast<uint64_t>(wanted) >= n)
    badInput(h.path, "layer " + std::to_string(wanted) + " is out of range: the file has " +
                         (n == 1 ? std::string("one layer (0)") : std::to_string(n) + " layers (" + range + ")"));
  return wanted;
}

}  // namespace

}  // namespace nrrd

VoxelData loadNrrd(const std::string& path, const LoadOptions& options) {
  using namespace nrrd;
  const Header header = readHeader(path, options);
  const Layout layout = parseLayout(header);
  const int first = firstSpatialAxis(layout);
  const std::array<uint64_t, 3> dims{layout.sizes[first], layout.sizes[first + 1],
                                     layout.sizes[first + 2]};
  checkDimensions(at(header, requireField(header, "sizes").line), dims);
  if (layout.layers > kMaxVoxels / (dims[0] * dims[1] * dims[2]))
    badInput(at(header, requireField(header, "sizes").line),
             std::to_string(layout.layers) + " label layers of " + std::to_string(dims[0]) + " x " +
                 std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                 " voxels are more samples than vf can hold");
  Geometry geometry = parseGeometry(header, layout);
  DataFiles files = findDataFiles(header, layout);

  VoxelData v;
  v.dims = {static_cast<size_t>(dims[0]), static_cast<size_t>(dims[1]),
            static_cast<size_t>(dims[2])};
  v.spacing = geometry.spacing;
  v.origin = geometry.origin;
  v.direction = geometry.direction;
  if (const Field* space = findField(header, "space")) {
    const std::string name = lower(space->value);
    if (name.rfind("right-anterior-superior", 0) == 0 || name.rfind("ras", 0) == 0) v.space = "RAS";
    if (name.rfind("left-anterior-superior", 0) == 0 || name.rfind("las", 0) == 0) v.space = "LAS";
  }
  v.type = layout.type;
  v.source = path;
  v.metadata = header.keyValues;
  const int layer = chooseLayer(header, layout, options.layer);
  if (layout.layers == 1) {
    readSamples(header, layout, files, v.values, v.voxelCount());
    return v;
  }
  // The layer axis is the fastest: layer l of voxel i is sample i * layers + l.
  const size_t layers = static_cast<size_t>(layout.layers);
  std::vector<float> all;
  readSamples(header, layout, files, all, v.voxelCount() * layers);
  allocateSamples(v.values, v.voxelCount(), path, options.limits);
  for (size_t i = 0, n = v.voxelCount(); i < n; ++i) v.values[i] = all[i * layers + layer];
  return v;
}

}  // namespace vf

