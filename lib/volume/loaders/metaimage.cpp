// MetaImage loader (.mha / .mhd), following ITK's MetaIO conventions.
//
// A MetaImage is a "Key = Value" text header whose last field is
// ElementDataFile; the samples follow in the same file (LOCAL), in a file
// named relative to the header, or one file per slice (LIST, or a
// printf-style pattern "slice%03d.raw min max step").
//
// Supported: 3-D scalar images of every MetaIO numeric element type, either
// byte order, raw or zlib (also gzip) compressed binary data, ASCII data
// (BinaryData = False), HeaderSize (including -1), ElementSpacing (ElementSize
// as fallback), Offset/Position/Origin and TransformMatrix/Rotation/
// Orientation. MetaIO keys are case-sensitive; we match them ignoring case.
// Not supported (clear errors): other NDims, multi-channel elements,
// non-Image objects, string/array element types, LIST of 3-D files, and
// slice-name patterns containing spaces.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/loaders.h"
#include "volume/voxel_data.h"

namespace vf {

namespace {

struct Field {
  std::string key;    // as written
  std::string value;  // trimmed
  int line = 0;
};

struct Header {
  std::string path;
  std::vector<Field> fields;
  size_t dataStart = 0;  // first byte after the ElementDataFile line
};

// How the samples are stored, gathered from the header once.
struct Encoding {
  ScalarType type = ScalarType::UInt8;
  Endian endian = Endian::Little;
  bool binary = true;
  bool compressed = false;
  uint64_t compressedSize = 0;  // 0: unknown, the rest of the file
  int64_t headerSize = 0;       // MetaIO: >0 absolute data offset, -1 data at the end
  std::string dataLine;         // "header line N" of ElementDataFile, for messages
};

bool sameKey(const std::string& a, const char* b) {
  size_t n = 0;
  for (; b[n]; ++n)
    if (n >= a.size() || std::tolower(static_cast<unsigned char>(a[n])) !=
                             std::tolower(static_cast<unsigned char>(b[n])))
      return false;
  return n == a.size();
}

std::string at(const Field& f) { return "header line " + std::to_string(f.line) + ": "; }

[[noreturn]] void badField(const Header& h, const Field& f, const std::string& problem) {
  badInput(h.path, at(f) + f.key + " " + problem);
}

// Splits the text header into fields. The header ends at ElementDataFile;
// anything after it is sample data (or, for LIST, the slice file names).
Header parseHeader(const std::string& path, const std::vector<uint8_t>& bytes) {
  Header h;
  h.path = path;
  size_t pos = 0;
  int line = 0;
  while (pos < bytes.size()) {
    ++line;
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    const size_t next = end < bytes.size() ? end + 1 : end;
    std::string text(reinterpret_cast<const char*>(bytes.data()) + pos, end - pos);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    for (unsigned char c : text)
      if ((c < 0x20 && c != '\t') || c == 0x7f)
        badInput(path, "header line " + std::to_string(line) +
                           ": binary data before ElementDataFile (not a MetaImage header, or "
                           "ElementDataFile is missing)");
    const std::string t = trim(text);
    pos = next;
    if (t.empty() || t[0] == '#') continue;
    const size_t eq = t.find('=');
    if (eq == std::string::npos || eq == 0)
      badInput(path, "header line " + std::to_string(line) + ": expected 'Key = Value', got " +
                         quoteText(t));
    h.fields.push_back({trim(t.substr(0, eq)), trim(t.substr(eq + 1)), line});
    if (sameKey(h.fields.back().key, "ElementDataFile")) {
      h.dataStart = next;
      return h;
    }
  }
  badInput(path, "header has no ElementDataFile field (it must be the last header field)");
}

// The last occurrence of the first name present (MetaIO lets later lines
// override earlier ones; aliases are tried in order of preference).
const Field* findField(const Header& h, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (auto it = h.fields.rbegin(); it != h.fields.rend(); ++it)
      if (sameKey(it->key, name)) return &*it;
  return nullptr;
}

const Field& requireField(const Header& h, const char* name) {
  const Field* f = findField(h, {name});
  if (!f) badInput(h.path, std::string("header has no ") + name + " field");
  return *f;
}

std::vector<double> numbersOf(const Header& h, const Field& f, size_t count) {
  std::vector<double> out;
  for (const std::string& w : words(f.value)) {
    char* end = nullptr;
    errno = 0;
    double d = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || errno == ERANGE || !std::isfinite(d))
      badField(h, f, "has a value that is not a number: " + quoteText(w));
    out.push_back(d);
  }
  if (out.size() != count)
    badField(h, f, "needs " + std::to_string(count) + " numbers, got " + quoteText(f.value));
  return out;
}

int64_t integerOf(const Header& h, const Field& f) {
  const std::vector<std::string> w = words(f.value);
  char* end = nullptr;
  errno = 0;
  long long n = w.size() == 1 ? std::strtoll(w[0].c_str(), &end, 10) : 0;
  if (w.size() != 1 || end != w[0].c_str() + w[0].size() || errno == ERANGE)
    badField(h, f, "must be one integer, got " + quoteText(f.value));
  return n;
}

bool boolOf(const Header& h, const Field& f) {
  if (sameKey(f.value, "True") || f.value == "1") return true;
  if (sameKey(f.value, "False") || f.value == "0") return false;
  badField(h, f, "must be True or False, got " + quoteText(f.value));
}

bool optionalBool(const Header& h, std::initializer_list<const char*> names, bool fallback) {
  const Field* f = findField(h, names);
  return f ? boolOf(h, *f) : fallback;
}

std::array<uint64_t, 3> readDims(const Header& h) {
  const Field* obj = findField(h, {"ObjectType"});
  if (obj && !sameKey(obj->value, "Image"))
    badField(h, *obj, "is " + quoteText(obj->value) + "; only Image objects hold volumes");
  const Field& nd = requireField(h, "NDims");
  if (integerOf(h, nd) != 3) badField(h, nd, "is " + nd.value + "; only 3-D images are supported");
  const Field& ds = requireField(h, "DimSize");
  const std::vector<std::string> w = words(ds.value);
  if (w.size() != 3) badField(h, ds, "needs 3 sizes, got " + quoteText(ds.value));
  std::array<uint64_t, 3> dims{};
  for (int i = 0; i < 3; ++i) {
    const std::string& s = w[i];
    char* end = nullptr;
    errno = 0;
    unsigned long long n = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || !std::isdigit(static_cast<unsigned char>(s[0])) ||
        end != s.c_str() + s.size() || errno == ERANGE)
      badField(h, ds, "must hold non-negative integers, got " + quoteText(ds.value));
    dims[i] = n;
  }
  return dims;
}

// MetaIO's MET_ValueTypeSize gives MET_LONG/MET_ULONG 4 bytes on every
// platform (ITK writes a 64-bit C++ long as MET_LONG_LONG), so they are 32-bit.
ScalarType readElementType(const Header& h) {
  struct Name {
    const char* name;
    ScalarType type;
  };
  static const Name kTypes[] = {
      {"MET_UCHAR", ScalarType::UInt8},       {"MET_CHAR", ScalarType::Int8},
      {"MET_USHORT", ScalarType::UInt16},     {"MET_SHORT", ScalarType::Int16},
      {"MET_UINT", ScalarType::UInt32},       {"MET_INT", ScalarType::Int32},
      {"MET_ULONG", ScalarType::UInt32},      {"MET_LONG", ScalarType::Int32},
      {"MET_ULONG_LONG", ScalarType::UInt64}, {"MET_LONG_LONG", ScalarType::Int64},
      {"MET_FLOAT", ScalarType::Float32},     {"MET_DOUBLE", ScalarType::Float64}};
  const Field& f = requireField(h, "ElementType");
  for (const Name& n : kTypes)
    if (sameKey(f.value, n.name)) return n.type;
  badField(h, f,
           "is " + quoteText(f.value) +
               ", which is not a supported element type (MET_UCHAR, MET_CHAR, MET_USHORT, "
               "MET_SHORT, MET_UINT, MET_INT, MET_ULONG, MET_LONG, MET_ULONG_LONG, "
               "MET_LONG_LONG, MET_FLOAT, MET_DOUBLE)");
}

void checkChannels(const Header& h) {
  const Field* f = findField(h, {"ElementNumberOfChannels"});
  if (f && integerOf(h, *f) != 1)
    badField(h, *f, "is " + f->value + "; only single-channel (scalar) images are supported");
}

// Column lengths of a non-unit direction matrix are folded into the spacing,
// so the index-to-world mapping is kept exactly while `direction` stays unit.
void setDirection(const Header& h, const Field& f, const openvdb::math::Mat3d& m, VoxelData& v) {
  const std::string problem = applyDirectionColumns(v, m);
  if (!problem.empty()) badField(h, f, problem);
}

void readGeometry(const Header& h, VoxelData& v) {
  const Field* sp = findField(h, {"ElementSpacing"});
  if (!sp) sp = findField(h, {"ElementSize"});
  if (sp) {
    const std::vector<double> s = numbersOf(h, *sp, 3);
    for (int i = 0; i < 3; ++i) {
      if (!(s[i] > 0.0)) badField(h, *sp, "must be positive, got " + quoteText(sp->value));
      v.spacing[i] = s[i];
    }
  }
  if (const Field* off = findField(h, {"Offset", "Position", "Origin"})) {
    const std::vector<double> o = numbersOf(h, *off, 3);
    v.origin = openvdb::math::Vec3d(o[0], o[1], o[2]);
  }
  // ITK's MetaImageIO reads TransformMatrix[i*3 + j] as component j of the
  // direction of index axis i (and writes it the same way), so the nine
  // numbers list one axis direction after another: stored row i is our
  // column i.
  if (const Field* tm = findField(h, {"TransformMatrix", "Rotation", "Orientation"})) {
    const std::vector<double> m = numbersOf(h, *tm, 9);
    openvdb::math::Mat3d d;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d(j, i) = m[3 * i + j];
    setDirection(h, *tm, d, v);
  }
}

Encoding readEncoding(const Header& h, ScalarType type) {
  Encoding e;
  e.type = type;
  e.endian = optionalBool(h, {"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}, false)
                 ? Endian::Big
                 : Endian::Little;
  e.binary = optionalBool(h, {"BinaryData"}, true);
  e.compressed = optionalBool(h, {"CompressedData"}, false);
  if (e.compressed && !e.binary)
    badInput(h.path, "header says CompressedData = True but BinaryData = False");
  if (const Field* f = findField(h, {"CompressedDataSize"})) {
    const int64_t n = integerOf(h, *f);
    if (n < 0) badField(h, *f, "must not be negative");
    e.compressedSize = static_cast<uint64_t>(n);
  }
  if (const Field* f = findField(h, {"HeaderSize"})) {
    e.headerSize = integerOf(h, *f);
    if (e.headerSize < -1) badField(h, *f, "must be -1 or a byte count, got " + f->value);
  }
  e.dataLine = "header line " + std::to_string(h.fields.back().line);
  return e;
}

// ---- sample data ----------------------------------------------------------

std::string sizeText(uint64_t n) { return std::to_string(n) + " bytes"; }

// Where the samples of one data file begin, honouring HeaderSize as MetaIO
// does: a positive value is the absolute offset of the data, -1 places the
// data at the very end of the file.
size_t dataBegin(const Header& h, const std::string& file, size_t fileSize, size_t start,
                 const Encoding& e, uint64_t need, uint64_t compressedSize) {
  if (e.headerSize > 0) {
    const uint64_t hs = static_cast<uint64_t>(e.headerSize);
    if (hs > fileSize)
      badInput(file, "HeaderSize " + std::to_string(hs) + " is past the end of the file (" +
                         sizeText(fileSize) + ")");
    if (hs < start)
      badInput(file, "HeaderSize " + std::to_string(hs) + " points inside the text header (" +
                         sizeText(start) + ")");
    return static_cast<size_t>(hs);
  }
  if (e.headerSize == -1) {
    if (!e.binary) badInput(h.path, "HeaderSize = -1 needs binary data");
    if (e.compressed && compressedSize == 0)
      badInput(h.path, "HeaderSize = -1 with compressed data needs CompressedDataSize");
    const uint64_t tail = e.compressed ? compressedSize : need;
    if (tail > fileSize - start)
      badInput(file, "data truncated: HeaderSize = -1 needs the last " + sizeText(tail) +
                         " but only " + sizeText(fileSize - start) + " are available");
    return static_cast<size_t>(fileSize - tail);
  }
  return start;
}

void decodeAscii(const std::string& file, const uint8_t* p, size_t size, size_t count,
                 LazySamples& out, size_t offset) {
  checkStoredSize(file, size, minAsciiBytes(count), std::to_string(count) + " ASCII samples");
  const std::string text(reinterpret_cast<const char*>(p), size);
  const std::string problem = parseAsciiSamples(text.c_str(), count, out.at(offset), "DimSize");
  if (!problem.empty()) badInput(file, problem);
}

std::vector<uint8_t> inflateData(const std::string& file, const uint8_t* p, size_t size,
                                 size_t need, const Encoding& e) {
  const bool gzip = looksGzipped(p, size);
  const std::string needs = "DimSize x " + std::string(scalarName(e.type)) + " needs " +
                            sizeText(need) + ", ElementDataFile at " + e.dataLine;
  try {
    return inflateStream(file, p, size, need, gzip);
  } catch (const Error& err) {
    // A lying DimSize shows up here (inflateStream says which way it is off).
    throw Error(err.kind(), std::string(err.what()) + " (" + needs + ")");
  }
}

// Decodes `count` samples stored in data[0..size) from byte `start` on (the
// whole volume, or one slice of a LIST).
void decodeChunk(const Header& h, const std::string& file, const uint8_t* data, size_t size,
                 size_t start, const Encoding& e, uint64_t compressedSize, size_t count,
                 LazySamples& out, size_t offset) {
  const uint64_t need = static_cast<uint64_t>(count) * scalarSize(e.type);
  const size_t begin = dataBegin(h, file, size, start, e, need, compressedSize);
  const uint8_t* p = data + begin;
  const size_t avail = size - begin;
  if (!e.binary) return decodeAscii(file, p, avail, count, out, offset);
  if (e.compressed) {
    const uint64_t csize = compressedSize ? compressedSize : avail;
    if (csize > avail)
      badInput(file, "data truncated: CompressedDataSize is " + sizeText(csize) + " but only " +
                         sizeText(avail) + " follow the header");
    const std::vector<uint8_t> raw =
        inflateData(file, p, static_cast<size_t>(csize), static_cast<size_t>(need), e);
    return decodeSamples(raw.data(), count, e.type, e.endian, out.at(offset));
  }
  if (avail != need)
    badInput(file, std::string(avail < need ? "data truncated" : "data size mismatch") + ": " +
                       sizeText(avail) + " of data, but DimSize x " + scalarName(e.type) +
                       " needs " + sizeText(need) + " (ElementDataFile at " + e.dataLine + ")");
  decodeSamples(p, count, e.type, e.endian, out.at(offset));
}

// "%03d"-style pattern with exactly one integer conversion; anything else is
// refused rather than handed to printf.
std::string formatIndex(const Header& h, const Field& f, const std::string& pattern, long long i) {
  std::string out;
  bool used = false;
  for (size_t k = 0; k < pattern.size(); ++k) {
    if (pattern[k] != '%') {
      out += pattern[k];
      continue;
    }
    if (k + 1 < pattern.size() && pattern[k + 1] == '%') {
      out += '%';
      ++k;
      continue;
    }
    size_t j = k + 1;
    const bool zero = j < pattern.size() && pattern[j] == '0';
    size_t width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])))
      width = width * 10 + static_cast<size_t>(pattern[j++] - '0');
    if (used || j >= pattern.size() || pattern[j] != 'd' || width > 32)
      badField(h, f, "pattern " + quoteText(pattern) + " must hold one %d (or %0Nd) conversion");
    std::string num = std::to_string(i);
    if (num.size() < width) num.insert(0, width - num.size(), zero ? '0' : ' ');
    out += num;
    used = true;
    k = j;
  }
  if (!used) badField(h, f, "pattern " + quoteText(pattern) + " has no %d conversion");
  return out;
}

// Slice file names of "LIST [2D]" (one per line after the header) or of a
// "pattern min max step" ElementDataFile. Pattern names are made one at a
// time, so a huge (but consistent) DimSize stops at the first missing file
// instead of first building every name.
struct SliceNames {
  std::vector<std::string> listed;
  std::string pattern;
  long long first = 0, step = 1;
  std::string name(const Header& h, const Field& f, uint64_t z) const {
    if (pattern.empty()) return listed[z];
    return formatIndex(h, f, pattern, first + static_cast<long long>(z) * step);
  }
};

SliceNames sliceFiles(const Header& h, const std::vector<uint8_t>& bytes, const Field& f,
                      uint64_t slices) {
  const std::vector<std::string> w = words(f.value);
  SliceNames names;
  if (sameKey(w[0], "LIST")) {
    if (w.size() > 2 || (w.size() == 2 && !sameKey(w[1], "2D")))
      badField(h, f, "LIST must hold 2-D slices ('LIST' or 'LIST 2D'), got " + quoteText(f.value));
    std::string rest(bytes.begin() + static_cast<std::ptrdiff_t>(h.dataStart), bytes.end());
    size_t pos = 0;
    while (pos <= rest.size()) {
      size_t end = rest.find('\n', pos);
      if (end == std::string::npos) end = rest.size();
      const std::string name = trim(rest.substr(pos, end - pos));
      if (!name.empty()) names.listed.push_back(name);
      pos = end + 1;
    }
    if (names.listed.size() != slices)
      badField(h, f,
               "lists " + std::to_string(names.listed.size()) + " slice files but DimSize has " +
                   std::to_string(slices) + " slices");
    return names;
  }
  if (w.size() > 4) badField(h, f, "pattern needs 'name%d min max step', got " + quoteText(f.value));
  // Bounded so first + (slices - 1) * step cannot overflow (slices <= 2^31).
  const long long limit = 1000000000;
  std::vector<long long> n{1, 0, 1};  // min, max (0: unchecked), step
  for (size_t i = 1; i < w.size(); ++i) {
    char* end = nullptr;
    errno = 0;
    n[i - 1] = std::strtoll(w[i].c_str(), &end, 10);
    if (end != w[i].c_str() + w[i].size() || errno == ERANGE || std::llabs(n[i - 1]) > limit)
      badField(h, f, "pattern range must be integers within +-" + std::to_string(limit) +
                         ", got " + quoteText(f.value));
  }
  if (n[0] < 0 || n[2] <= 0)
    badField(h, f, "pattern needs a non-negative first index and a positive step");
  if (w.size() >= 3 && n[0] + static_cast<long long>(slices - 1) * n[2] > n[1])
    badField(h, f,
             "pattern range " + w[1] + ".." + w[2] + " holds fewer files than DimSize's " +
                 std::to_string(slices) + " slices");
  names.pattern = w[0];
  names.first = n[0];
  names.step = n[2];
  names.name(h, f, 0);  // validates the pattern before any file is looked for
  return names;
}

std::vector<uint8_t> readDataFile(const Header& h, const Field& f, const std::string& name,
                                  const LoadOptions& options, std::string& resolved) {
  resolved = resolveDataFile(h.path, "header line " + std::to_string(f.line) + ": ElementDataFile",
                             name, options.allowOutsideData);
  return readFileBytes(resolved, options.limits);
}

void readElementData(const Header& h, const std::vector<uint8_t>& bytes, const Encoding& e,
                     const LoadOptions& options, VoxelData& v) {
  const Field& f = h.fields.back();  // ElementDataFile
  if (f.value.empty()) badField(h, f, "is empty");
  const std::vector<std::string> w = words(f.value);
  LazySamples out{v.values, v.voxelCount(), h.path, options.limits};
  std::string file;
  if (sameKey(f.value, "LOCAL")) {
    decodeChunk(h, h.path, bytes.data(), bytes.size(), h.dataStart, e, e.compressedSize,
                v.voxelCount(), out, 0);
  } else if (sameKey(w[0], "LIST") || f.value.find('%') != std::string::npos) {
    const size_t slice = v.dims[0] * v.dims[1];
    const SliceNames names = sliceFiles(h, bytes, f, v.dims[2]);
    for (size_t z = 0; z < v.dims[2]; ++z) {
      const std::vector<uint8_t> data = readDataFile(h, f, names.name(h, f, z), options, file);
      // CompressedDataSize describes a single data file, not each slice.
      decodeChunk(h, file, data.data(), data.size(), 0, e, 0, slice, out, z * slice);
    }
  } else {
    const std::vector<uint8_t> data = readDataFile(h, f, f.value, options, file);
    decodeChunk(h, file, data.data(), data.size(), 0, e, e.compressedSize, v.voxelCount(), out, 0);
  }
}

}  // namespace

VoxelData loadMetaImage(const std::string& path, const LoadOptions& options) {
  const std::vector<uint8_t> bytes = readFileBytes(path, options.limits);
  const Header h = parseHeader(path, bytes);
  VoxelData v;
  v.source = path;
  const std::array<uint64_t, 3> dims = readDims(h);
  v.type = readElementType(h);
  checkChannels(h);
  readGeometry(h, v);
  const Encoding e = readEncoding(h, v.type);
  checkDimensions(path, dims);
  for (int i = 0; i < 3; ++i) v.dims[i] = static_cast<size_t>(dims[i]);
  readElementData(h, bytes, e, options, v);
  return v;
}

}  // namespace vf
