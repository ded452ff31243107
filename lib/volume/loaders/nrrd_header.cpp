// The NRRD header, read line by line: the magic and version, "field: value"
// lines (folding teem's historical spellings, refusing unknown and repeated
// fields), the file names of "data file: LIST", and where attached data
// starts; then the sample layout those fields describe (dimension, sizes,
// type, encoding, byte order, line and byte skips). Every field keeps its
// line number, so a problem is reported at the line that caused it.
#include <charconv>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/nrrd_internal.h"

namespace vf::nrrd {

bool parseInt(const std::string& s, long long& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && b != e;
}

// Locale-independent; accepts "nan", which NRRD uses for unknown per-axis values.
bool parseDouble(std::string_view s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && b != e;
}

std::string at(const Header& h, int line) { return h.path + ": line " + std::to_string(line); }

namespace {

// Every field teem defines, after folding the historical one-word spellings.
const std::map<std::string, std::string>& fieldAliases() {
  static const std::map<std::string, std::string> aliases = {
      {"datafile", "data file"},   {"lineskip", "line skip"}, {"byteskip", "byte skip"},
      {"axismins", "axis mins"},   {"axismaxs", "axis maxs"}, {"centers", "centerings"},
      {"oldmin", "old min"},       {"oldmax", "old max"},     {"blocksize", "block size"}};
  return aliases;
}

const std::set<std::string>& knownFields() {
  static const std::set<std::string> fields = {
      "content", "number", "type", "block size", "dimension", "space", "space dimension",
      "sizes", "spacings", "thicknesses", "axis mins", "axis maxs", "space directions",
      "centerings", "kinds", "labels", "units", "min", "max", "old min", "old max",
      "endian", "encoding", "line skip", "byte skip", "sample units", "space units",
      "space origin", "measurement frame", "data file"};
  return fields;
}

std::string canonicalField(const std::string& name) {
  std::string n = lower(trim(name));
  auto alias = fieldAliases().find(n);
  return alias == fieldAliases().end() ? n : alias->second;
}

// Returns the next line without its terminator, or nothing at end of file.
std::optional<std::string> nextLine(const std::vector<uint8_t>& bytes, size_t& pos) {
  if (pos >= bytes.size()) return std::nullopt;
  const uint8_t* begin = bytes.data() + pos;
  const void* nl = std::memchr(begin, '\n', bytes.size() - pos);
  size_t len = nl ? static_cast<size_t>(static_cast<const uint8_t*>(nl) - begin)
                  : bytes.size() - pos;
  pos += len + (nl ? 1 : 0);
  std::string line(reinterpret_cast<const char*>(begin), len);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

void checkMagic(const Header& h, const std::optional<std::string>& first) {
  std::string magic = first ? trim(*first) : "";
  if (magic.rfind("NRRD000", 0) != 0)
    badInput(h.path, "not an NRRD file: line 1 is " + quoteText(magic.substr(0, 40), '"') +
                         ", expected the magic \"NRRD000\" followed by a version digit");
  if (magic.size() != 8 || magic[7] < '1' || magic[7] > '5')
    badInput(h.path, "line 1: unsupported NRRD version " + quoteText(magic, '"') +
                         " (this reader handles NRRD0001 to NRRD0005)");
}

// Unknown fields are refused, as teem refuses them: ignoring a misspelt
// "space directions" would silently misplace the whole volume.
void addField(Header& h, const std::string& name, const std::string& value, int line) {
  if (!knownFields().count(name))
    badInput(at(h, line), "unknown NRRD field " + quoteText(name, '"') +
                              " (custom data belongs in \"key:=value\" lines)");
  auto [it, inserted] = h.fields.emplace(name, Field{value, line});
  if (!inserted)
    badInput(at(h, line), "field " + quoteText(name, '"') + " given twice (first on line " +
                              std::to_string(it->second.line) + ")");
}

// What a header may hold in "key:=value" lines: 3D Slicer writes a few
// dozen per segment, so these bounds only stop a hostile header.
constexpr size_t kMaxKeyValues = 100000;
constexpr size_t kMaxKeyValueBytes = size_t(1) << 20;

// NRRD escapes "\n" and "\\" in keys and values; other backslashes stay.
std::string unescapeKeyValue(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size() && (s[i + 1] == 'n' || s[i + 1] == '\\')) {
      out += s[++i] == 'n' ? '\n' : '\\';
      continue;
    }
    out += s[i];
  }
  return out;
}

// Kept for VoxelData::metadata; a key given twice keeps its last value, as teem does.
void addKeyValue(Header& h, std::string_view key, std::string_view value, int line) {
  if (key.size() > kMaxKeyValueBytes || value.size() > kMaxKeyValueBytes)
    badInput(at(h, line), "key/value pair " + quoteText(key, '"') + " is over 1 MiB");
  if (key.empty()) badInput(at(h, line), "key/value pair with an empty key");
  std::string k = unescapeKeyValue(key);
  if (!h.keyValues.count(k) && h.keyValues.size() >= kMaxKeyValues)
    badInput(at(h, line), "more than " + std::to_string(kMaxKeyValues) + " key/value pairs");
  h.keyValues[k] = unescapeKeyValue(value);
}

// "name: value" is a field, "key:=value" a key/value pair (kept as metadata).
// A key may itself contain ':', so ":=" wins unless a real field name precedes it.
void parseHeaderLine(Header& h, const std::string& line, int lineNo) {
  size_t colon = line.find(':');
  if (colon == std::string::npos)
    badInput(at(h, lineNo), "expected \"field: value\", got " + quoteText(line, '"'));
  size_t kv = line.find(":=");
  std::string name = canonicalField(line.substr(0, colon));
  if (kv != std::string::npos && (kv == colon || !knownFields().count(name))) {
    std::string_view l(line);
    return addKeyValue(h, l.substr(0, kv), l.substr(kv + 2), lineNo);
  }
  addField(h, name, trim(std::string_view(line).substr(colon + 1)), lineNo);
}

}  // namespace

bool isListDataFile(const std::string& value) {
  auto words = vf::words(value);
  return !words.empty() && words[0] == "LIST";
}

namespace {

// After "data file: LIST" the rest of the header names the data files.
void readListedFiles(Header& h, size_t& pos, int& lineNo) {
  while (auto line = nextLine(h.bytes, pos)) {
    ++lineNo;
    std::string name = trim(*line);
    if (name.empty()) break;
    h.listedFiles.push_back(name);
  }
}

}  // namespace

Header readHeader(const std::string& path, const LoadOptions& options) {
  Header h;
  h.path = path;
  h.allowOutsideData = options.allowOutsideData;
  h.limits = options.limits;
  h.bytes = readFileBytes(path, h.limits);
  size_t pos = 0;
  int lineNo = 1;
  checkMagic(h, nextLine(h.bytes, pos));
  while (auto line = nextLine(h.bytes, pos)) {
    ++lineNo;
    if (line->empty()) {
      h.dataOffset = pos;
      break;
    }
    if ((*line)[0] == '#') continue;
    parseHeaderLine(h, *line, lineNo);
    auto df = h.fields.find("data file");
    if (df != h.fields.end() && df->second.line == lineNo && isListDataFile(df->second.value)) {
      readListedFiles(h, pos, lineNo);
      break;
    }
  }
  h.lastLine = lineNo;
  return h;
}

const Field* findField(const Header& h, const std::string& name) {
  auto it = h.fields.find(name);
  return it == h.fields.end() ? nullptr : &it->second;
}

const Field& requireField(const Header& h, const std::string& name) {
  const Field* f = findField(h, name);
  if (!f) badInput(h.path, "header lacks the required field " + quoteText(name, '"'));
  return *f;
}

namespace {

// True when "kinds" gives `axis` the kind "list" (how 3D Slicer marks the
// layer axis of a .seg.nrrd); the count of kinds is checked with the geometry.
bool isListAxis(const Header& h, size_t axis) {
  const Field* f = findField(h, "kinds");
  if (!f) return false;
  auto kinds = vf::words(f->value);
  return axis < kinds.size() && lower(kinds[axis]) == "list";
}

int parseDimension(const Header& h) {
  const Field& f = requireField(h, "dimension");
  long long d = 0;
  if (!parseInt(f.value, d) || d < 1)
    badInput(at(h, f.line), "dimension " + quoteText(f.value, '"') + " is not a positive integer");
  if (d != 3 && d != 4)
    badInput(at(h, f.line), "dimension " + std::to_string(d) +
                                " is not supported: vf handles 3D scalar volumes");
  return static_cast<int>(d);
}

std::vector<uint64_t> parseSizes(const Header& h, int dimension) {
  const Field& f = requireField(h, "sizes");
  auto words = vf::words(f.value);
  if (static_cast<int>(words.size()) != dimension)
    badInput(at(h, f.line), "sizes has " + std::to_string(words.size()) +
                                " values but dimension is " + std::to_string(dimension));
  std::vector<uint64_t> sizes;
  for (const auto& w : words) {
    long long n = 0;
    if (!parseInt(w, n) || n < 1)
      badInput(at(h, f.line), "sizes: " + quoteText(w, '"') + " is not a positive integer");
    sizes.push_back(static_cast<uint64_t>(n));
  }
  // A leading axis of size 1 is how many tools save a scalar volume as 4D;
  // a leading "list" axis holds the label layers of a 3D Slicer segmentation.
  if (dimension == 4 && sizes[0] != 1 && !isListAxis(h, 0))
    badInput(at(h, f.line), "4D data with " + std::to_string(sizes[0]) +
                                " values per voxel is not supported: vf handles scalar "
                                "volumes (4D is accepted only when the first axis has size 1, "
                                "or is a \"list\" of label layers)");
  return sizes;
}

// Collapses runs of spaces so "unsigned  short" matches like teem does.
std::string normaliseTypeName(const std::string& s) {
  std::string out;
  for (const auto& w : words(lower(s))) out += (out.empty() ? "" : " ") + w;
  return out;
}

std::optional<ScalarType> scalarTypeNamed(const std::string& name) {
  static const std::map<std::string, ScalarType> types = {
      {"signed char", ScalarType::Int8},      {"int8", ScalarType::Int8},
      {"int8_t", ScalarType::Int8},           {"uchar", ScalarType::UInt8},
      {"unsigned char", ScalarType::UInt8},   {"uint8", ScalarType::UInt8},
      {"uint8_t", ScalarType::UInt8},         {"short", ScalarType::Int16},
      {"short int", ScalarType::Int16},       {"signed short", ScalarType::Int16},
      {"signed short int", ScalarType::Int16}, {"int16", ScalarType::Int16},
      {"int16_t", ScalarType::Int16},         {"ushort", ScalarType::UInt16},
      {"unsigned short", ScalarType::UInt16}, {"unsigned short int", ScalarType::UInt16},
      {"uint16", ScalarType::UInt16},         {"uint16_t", ScalarType::UInt16},
      {"int", ScalarType::Int32},             {"signed int", ScalarType::Int32},
      {"int32", ScalarType::Int32},           {"int32_t", ScalarType::Int32},
      {"uint", ScalarType::UInt32},           {"unsigned int", ScalarType::UInt32},
      {"uint32", ScalarType::UInt32},         {"uint32_t", ScalarType::UInt32},
      {"longlong", ScalarType::Int64},        {"long long", ScalarType::Int64},
      {"long long int", ScalarType::Int64},   {"signed long long", ScalarType::Int64},
      {"signed long long int", ScalarType::Int64}, {"int64", ScalarType::Int64},
      {"int64_t", ScalarType::Int64},         {"ulonglong", ScalarType::UInt64},
      {"unsigned long long", ScalarType::UInt64},
      {"unsigned long long int", ScalarType::UInt64},
      {"uint64", ScalarType::UInt64},         {"uint64_t", ScalarType::UInt64},
      {"float", ScalarType::Float32},         {"double", ScalarType::Float64}};
  auto it = types.find(normaliseTypeName(name));
  if (it == types.end()) return std::nullopt;
  return it->second;
}

ScalarType parseType(const Header& h) {
  const Field& f = requireField(h, "type");
  if (normaliseTypeName(f.value) == "block")
    badInput(at(h, f.line), "type \"block\" (opaque fixed-size records) is not supported: "
                            "vf needs scalar voxels");
  auto type = scalarTypeNamed(f.value);
  if (!type)
    badInput(at(h, f.line), "unknown type " + quoteText(f.value, '"') +
                                " (expected an integer type such as uchar or short, "
                                "or float/double)");
  return *type;
}

Encoding parseEncoding(const Header& h) {
  const Field& f = requireField(h, "encoding");
  std::string e = lower(f.value);
  if (e == "raw") return Encoding::Raw;
  if (e == "gzip" || e == "gz") return Encoding::Gzip;
  if (e == "ascii" || e == "text" || e == "txt") return Encoding::Ascii;
  if (e == "hex") return Encoding::Hex;
  if (e == "bzip2" || e == "bz2" || e == "zrl")
    badInput(at(h, f.line), "unsupported encoding " + quoteText(f.value, '"') +
                                " (vf reads raw, gzip, ascii and hex; re-save with e.g. "
                                "\"unu save -e gzip\")");
  badInput(at(h, f.line), "unknown encoding " + quoteText(f.value, '"') +
                              " (expected raw, gzip, ascii or hex)");
}

// Byte order only matters for multi-byte samples stored as bytes.
Endian parseEndian(const Header& h, ScalarType type, Encoding encoding) {
  const Field* f = findField(h, "endian");
  const bool needed = scalarSize(type) > 1 && encoding != Encoding::Ascii;
  if (!f) {
    if (needed)
      badInput(h.path, std::string("header lacks the \"endian\" field, required for ") +
                           scalarName(type) + " data");
    return hostEndian();
  }
  std::string e = lower(f->value);
  if (e == "little") return Endian::Little;
  if (e == "big") return Endian::Big;
  badInput(at(h, f->line), "endian " + quoteText(f->value, '"') + " is neither \"little\" nor \"big\"");
}

long long parseSkip(const Header& h, const std::string& name, long long lowest) {
  const Field* f = findField(h, name);
  if (!f) return 0;
  long long n = 0;
  if (!parseInt(f->value, n) || n < lowest)
    badInput(at(h, f->line), name + " " + quoteText(f->value, '"') + " must be an integer >= " +
                                 std::to_string(lowest));
  return n;
}

}  // namespace

Layout parseLayout(const Header& h) {
  Layout l;
  l.dimension = parseDimension(h);
  l.sizes = parseSizes(h, l.dimension);
  if (l.dimension == 4) l.layers = l.sizes[0];
  l.type = parseType(h);
  l.encoding = parseEncoding(h);
  l.endian = parseEndian(h, l.type, l.encoding);
  l.lineSkip = parseSkip(h, "line skip", 0);
  l.byteSkip = parseSkip(h, "byte skip", -1);
  // -1 means "the data is the last bytes of the file", which only has a size for raw.
  if (l.byteSkip == -1 && l.encoding != Encoding::Raw)
    badInput(at(h, findField(h, "byte skip")->line),
             "byte skip -1 (data at end of file) is only possible with raw encoding");
  return l;
}

}  // namespace vf::nrrd
