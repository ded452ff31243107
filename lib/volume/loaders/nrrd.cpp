// NRRD reader (teem's format, magic NRRD0001..NRRD0005). Reads 3D scalar
// volumes (and 4D ones whose first axis has size 1) from attached .nrrd files
// and detached .nhdr headers, whose data may be one file, a LIST of files or a
// printf-style "%d" pattern of files. Encodings: raw, gzip (and zlib-wrapped
// data labelled gzip), ascii and hex; bzip2 and zrl are refused. Geometry
// comes from "space directions"/"space origin" or, for files without a space,
// from "spacings" and "axis mins"/"axis maxs" with their centerings.
//
// World coordinates are those of the file's own "space" (e.g. LPS for most
// DICOM-derived files, RAS for others): directions and origin are stored as
// given, never converted to another convention.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/loaders.h"

namespace vf {

namespace {

using openvdb::math::Mat3d;
using openvdb::math::Vec3d;

// ---------------------------------------------------------------- text helpers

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

// ---------------------------------------------------------------- header

struct Field {
  std::string value;
  int line = 0;
};

struct Header {
  std::string path;
  std::vector<uint8_t> bytes;  // the whole header file; attached data lives here too
  std::map<std::string, Field> fields;
  std::vector<std::string> listedFiles;  // lines after "data file: LIST"
  std::optional<size_t> dataOffset;      // start of attached data, if a blank line ended the header
  int lastLine = 0;
  bool allowOutsideData = false;         // LoadOptions: data files outside the header's folder
};

std::string at(const Header& h, int line) { return h.path + ": line " + std::to_string(line); }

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

// "name: value" is a field, "key:=value" a key/value pair we have no use for.
// A key may itself contain ':', so ":=" wins unless a real field name precedes it.
void parseHeaderLine(Header& h, const std::string& line, int lineNo) {
  size_t colon = line.find(':');
  if (colon == std::string::npos)
    badInput(at(h, lineNo), "expected \"field: value\", got " + quoteText(line, '"'));
  size_t kv = line.find(":=");
  std::string name = canonicalField(line.substr(0, colon));
  if (kv != std::string::npos && (kv == colon || !knownFields().count(name))) return;
  addField(h, name, trim(std::string_view(line).substr(colon + 1)), lineNo);
}

bool isListDataFile(const std::string& value) {
  auto words = vf::words(value);
  return !words.empty() && words[0] == "LIST";
}

// After "data file: LIST" the rest of the header names the data files.
void readListedFiles(Header& h, size_t& pos, int& lineNo) {
  while (auto line = nextLine(h.bytes, pos)) {
    ++lineNo;
    std::string name = trim(*line);
    if (name.empty()) break;
    h.listedFiles.push_back(name);
  }
}

Header readHeader(const std::string& path) {
  Header h;
  h.path = path;
  h.bytes = readFileBytes(path);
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

// ---------------------------------------------------------------- layout

enum class Encoding { Raw, Gzip, Ascii, Hex };

struct Layout {
  int dimension = 0;
  std::vector<uint64_t> sizes;  // all NRRD axes, fastest first
  ScalarType type = ScalarType::UInt8;
  Encoding encoding = Encoding::Raw;
  Endian endian = Endian::Little;
  long long lineSkip = 0;
  long long byteSkip = 0;
};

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
  // A leading axis of size 1 is how many tools save a scalar volume as 4D.
  if (dimension == 4 && sizes[0] != 1)
    badInput(at(h, f.line), "4D data with " + std::to_string(sizes[0]) +
                                " values per voxel is not supported: vf handles scalar "
                                "volumes (4D is accepted only when the first axis has size 1)");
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

Layout parseLayout(const Header& h) {
  Layout l;
  l.dimension = parseDimension(h);
  l.sizes = parseSizes(h, l.dimension);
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

// ---------------------------------------------------------------- geometry

struct Geometry {
  Vec3d spacing{1.0, 1.0, 1.0};
  Vec3d origin{0.0, 0.0, 0.0};
  Mat3d direction = Mat3d::identity();
};

// The volume's three spatial axes among the NRRD axes (skipping a leading size-1 axis).
int firstSpatialAxis(const Layout& l) { return l.dimension - 3; }

int spaceDimensionOf(const Header& h, const Field& f) {
  static const std::map<std::string, int> spaces = {
      {"right-anterior-superior", 3}, {"ras", 3}, {"left-anterior-superior", 3}, {"las", 3},
      {"left-posterior-superior", 3}, {"lps", 3}, {"scanner-xyz", 3}, {"3d-right-handed", 3},
      {"3d-left-handed", 3}, {"right-anterior-superior-time", 4}, {"rast", 4},
      {"left-anterior-superior-time", 4}, {"last", 4}, {"left-posterior-superior-time", 4},
      {"lpst", 4}, {"scanner-xyz-time", 4}, {"3d-right-handed-time", 4},
      {"3d-left-handed-time", 4}};
  auto it = spaces.find(lower(f.value));
  if (it == spaces.end()) badInput(at(h, f.line), "unknown space " + quoteText(f.value, '"'));
  return it->second;
}

// Files may name the space, give only its dimension, or (leniently) neither.
void checkSpaceIs3D(const Header& h) {
  const Field* space = findField(h, "space");
  const Field* dim = findField(h, "space dimension");
  int fromName = space ? spaceDimensionOf(h, *space) : 0;
  long long given = 0;
  if (dim && (!parseInt(dim->value, given) || given < 1))
    badInput(at(h, dim->line), "space dimension " + quoteText(dim->value, '"') +
                                   " is not a positive integer");
  if (space && dim && fromName != given)
    badInput(at(h, dim->line), "space dimension " + std::to_string(given) + " contradicts space " +
                                   quoteText(space->value, '"') + " (line " +
                                   std::to_string(space->line) + ")");
  int d = fromName ? fromName : static_cast<int>(given);
  if (d != 0 && d != 3)
    badInput(at(h, space ? space->line : dim->line),
             "a " + std::to_string(d) + "-dimensional space is not supported: vf needs 3D space");
}

// Parses "(x,y,z)", spaces allowed around the components.
Vec3d parseVector(const Header& h, const Field& f, const std::string& name,
                  const std::string& text) {
  std::string inner = text.substr(1, text.size() - 2);
  std::vector<double> comps;
  size_t start = 0;
  while (true) {
    size_t comma = inner.find(',', start);
    std::string part = trim(std::string_view(inner).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start));
    double v = 0;
    if (!parseDouble(part, v))
      badInput(at(h, f.line), name + ": " + quoteText(part, '"') + " in " + quoteText(text, '"') +
                                  " is not a number");
    comps.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (comps.size() != 3)
    badInput(at(h, f.line), name + ": vector " + quoteText(text, '"') + " has " +
                                std::to_string(comps.size()) +
                                " components, expected 3 (3D space)");
  return Vec3d(comps[0], comps[1], comps[2]);
}

// Splits "(1,0,0) none (0, 1, 0)" into vectors and "none" entries.
std::vector<std::optional<Vec3d>> parseVectors(const Header& h, const Field& f,
                                               const std::string& name) {
  std::vector<std::optional<Vec3d>> out;
  const std::string& s = f.value;
  size_t i = 0;
  while (true) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size()) return out;
    size_t end = i;
    if (s[i] == '(') {
      end = s.find(')', i);
      if (end == std::string::npos)
        badInput(at(h, f.line), name + ": vector " + quoteText(s.substr(i), '"') + " lacks its ')'");
      out.emplace_back(parseVector(h, f, name, s.substr(i, ++end - i)));
    } else {
      while (end < s.size() && !std::isspace(static_cast<unsigned char>(s[end]))) ++end;
      std::string word = s.substr(i, end - i);
      if (lower(word) != "none")
        badInput(at(h, f.line), name + ": expected a vector like (1,0,0) or none, got " +
                                    quoteText(word, '"'));
      out.emplace_back(std::nullopt);
    }
    i = end;
  }
}

bool finite(const Vec3d& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void applySpaceDirections(const Header& h, const Layout& l, const Field& f, Geometry& g) {
  auto vectors = parseVectors(h, f, "space directions");
  if (static_cast<int>(vectors.size()) != l.dimension)
    badInput(at(h, f.line), "space directions has " + std::to_string(vectors.size()) +
                                " entries but dimension is " + std::to_string(l.dimension));
  for (int i = 0; i < 3; ++i) {
    int axis = firstSpatialAxis(l) + i;
    const auto& v = vectors[axis];
    if (!v)
      badInput(at(h, f.line), "space directions: axis " + std::to_string(axis) +
                                  " is \"none\" but vf needs it to be a spatial axis");
    double len = v->length();
    if (!(len > 0.0) || !finite(*v))
      badInput(at(h, f.line), "space directions: axis " + std::to_string(axis) +
                                  " has a zero or non-finite vector");
    g.spacing[i] = len;
    g.direction.setCol(i, *v / len);
  }
  if (std::abs(g.direction.det()) < 1e-6)
    badInput(at(h, f.line), "space directions are not linearly independent");
}

std::vector<double> parsePerAxis(const Header& h, const Layout& l, const Field& f,
                                 const std::string& name) {
  auto words = vf::words(f.value);
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f.line), name + " has " + std::to_string(words.size()) +
                                " values but dimension is " + std::to_string(l.dimension));
  std::vector<double> values;
  for (const auto& w : words) {
    double v = 0;
    if (!parseDouble(w, v))
      badInput(at(h, f.line), name + ": " + quoteText(w, '"') + " is not a number");
    values.push_back(v);
  }
  return values;
}

// NRRD's default centering is cell; only "node" changes where samples sit.
std::vector<bool> nodeCentered(const Header& h, const Layout& l) {
  std::vector<bool> node(l.dimension, false);
  const Field* f = findField(h, "centerings");
  if (!f) return node;
  auto words = vf::words(lower(f->value));
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f->line), "centerings has " + std::to_string(words.size()) +
                                 " values but dimension is " + std::to_string(l.dimension));
  for (int i = 0; i < l.dimension; ++i) {
    if (words[i] != "node" && words[i] != "cell" && words[i] != "none" && words[i] != "???")
      badInput(at(h, f->line), "centerings: " + quoteText(words[i], '"') +
                                   " is not cell, node, none or ???");
    node[i] = words[i] == "node";
  }
  return node;
}

// Without a space, geometry is per axis: spacings, or else the extent given by
// axis mins/maxs. A negative spacing means the index runs against world axis i.
void applyAxisGeometry(const Header& h, const Layout& l, Geometry& g) {
  const Field* sp = findField(h, "spacings");
  const Field* mn = findField(h, "axis mins");
  const Field* mx = findField(h, "axis maxs");
  std::vector<double> spacings = sp ? parsePerAxis(h, l, *sp, "spacings") : std::vector<double>();
  std::vector<double> mins = mn ? parsePerAxis(h, l, *mn, "axis mins") : std::vector<double>();
  std::vector<double> maxs = mx ? parsePerAxis(h, l, *mx, "axis maxs") : std::vector<double>();
  std::vector<bool> node = nodeCentered(h, l);
  for (int i = 0; i < 3; ++i) {
    int axis = firstSpatialAxis(l) + i;
    double s = std::nan("");
    if (sp) s = spacings[axis];
    if (std::isnan(s) && mn && mx && std::isfinite(mins[axis]) && std::isfinite(maxs[axis])) {
      double intervals = static_cast<double>(l.sizes[axis]) - (node[axis] ? 1.0 : 0.0);
      if (intervals > 0) s = (maxs[axis] - mins[axis]) / intervals;
    }
    if (std::isnan(s)) s = 1.0;  // unknown spacing: unit voxels
    if (s == 0.0 || !std::isfinite(s))
      badInput(at(h, sp ? sp->line : mn->line),
               "spacing of axis " + std::to_string(axis) + " is zero or infinite");
    g.spacing[i] = std::abs(s);
    if (s < 0) g.direction(i, i) = -1.0;
    // Axis mins locate the first cell's edge for cell centering, its sample for node.
    if (mn && std::isfinite(mins[axis]))
      g.origin[i] = mins[axis] + (node[axis] ? 0.0 : 0.5 * s);
  }
}

void applySpaceOrigin(const Header& h, const Field& f, Geometry& g) {
  auto vectors = parseVectors(h, f, "space origin");
  if (vectors.size() != 1 || !vectors[0] || !finite(*vectors[0]))
    badInput(at(h, f.line), "space origin must be one finite vector like (0,0,0), got " +
                                quoteText(f.value, '"'));
  g.origin = *vectors[0];
}

// Without space directions, kinds are the only sign that an axis holds
// components (RGB, vectors, tensors) rather than positions; such data is not
// a scalar volume. Domain-like kinds, and any kind on a leading size-1 axis, pass.
void checkKinds(const Header& h, const Layout& l) {
  const Field* f = findField(h, "kinds");
  if (!f) return;
  auto words = vf::words(f->value);
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f->line), "kinds has " + std::to_string(words.size()) +
                                 " values but dimension is " + std::to_string(l.dimension));
  static const std::set<std::string> spatial = {"domain", "space", "time", "list", "scalar",
                                                "stub", "none", "???"};
  for (int axis = firstSpatialAxis(l); axis < l.dimension; ++axis)
    if (!spatial.count(lower(words[axis])))
      badInput(at(h, f->line), "axis " + std::to_string(axis) + " has kind " +
                                   quoteText(words[axis], '"') +
                                   ", so it is not a spatial axis: vf handles scalar volumes");
}

Geometry parseGeometry(const Header& h, const Layout& l) {
  checkSpaceIs3D(h);
  checkKinds(h, l);
  Geometry g;
  const Field* dirs = findField(h, "space directions");
  const Field* spacings = findField(h, "spacings");
  if (dirs && spacings)
    badInput(at(h, spacings->line), "both \"spacings\" and \"space directions\" (line " +
                                        std::to_string(dirs->line) +
                                        ") are given; NRRD allows only one");
  if (dirs) applySpaceDirections(h, l, *dirs, g);
  else applyAxisGeometry(h, l, g);
  if (const Field* origin = findField(h, "space origin")) applySpaceOrigin(h, *origin, g);
  return g;
}

// ---------------------------------------------------------------- data files

struct DataFiles {
  std::vector<std::string> paths;  // empty: data attached to the header
  int subdim = 0;                  // NRRD axes held by each file
  int line = 0;                    // of the "data file" field, for messages
};

int parseSubdim(const Header& h, const Field& f, const std::string& word, int dimension) {
  long long n = 0;
  if (!parseInt(word, n) || n < 1 || n > dimension)
    badInput(at(h, f.line), "data file: sub-dimension " + quoteText(word, '"') +
                                " must be an integer from 1 to " + std::to_string(dimension));
  return static_cast<int>(n);
}

// A "%d"-style pattern, validated so formatting cannot misbehave.
struct NamePattern {
  std::string before, after;
  bool zeroPad = false;
  int width = 0;
};

std::optional<NamePattern> parseNamePattern(const std::string& s) {
  NamePattern p;
  bool found = false;
  for (size_t i = 0; i < s.size(); ++i) {
    std::string& part = found ? p.after : p.before;
    if (s[i] != '%') { part += s[i]; continue; }
    if (i + 1 < s.size() && s[i + 1] == '%') { part += '%'; ++i; continue; }
    if (found) return std::nullopt;
    size_t j = i + 1;
    if (j < s.size() && s[j] == '0') { p.zeroPad = true; ++j; }
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j])) && p.width < 1000)
      p.width = p.width * 10 + (s[j++] - '0');
    if (j >= s.size() || (s[j] != 'd' && s[j] != 'i' && s[j] != 'u')) return std::nullopt;
    found = true;
    i = j;
  }
  if (!found) return std::nullopt;
  return p;
}

std::string formatName(const NamePattern& p, long long n) {
  std::string digits = std::to_string(n < 0 ? -n : n);
  std::string sign = n < 0 ? "-" : "";
  size_t len = digits.size() + sign.size();
  size_t pad = static_cast<size_t>(p.width) > len ? p.width - len : 0;
  std::string number = p.zeroPad ? sign + std::string(pad, '0') + digits
                                  : std::string(pad, ' ') + sign + digits;
  return p.before + number + p.after;
}

uint64_t filesNeeded(const Layout& l, int subdim) {
  uint64_t n = 1;
  for (int i = subdim; i < l.dimension; ++i) n *= l.sizes[i];
  return n;
}

void checkFileCount(const Header& h, const Layout& l, int line, uint64_t count, int subdim) {
  uint64_t needed = filesNeeded(l, subdim);
  if (count != needed)
    badInput(at(h, line), "data file names " + std::to_string(count) + " files but sizes with " +
                              std::to_string(subdim) + " axes per file need " +
                              std::to_string(needed));
}

std::string locateDataFile(const Header& h, int line, const std::string& name) {
  if (name == "-") badInput(at(h, line), "data file \"-\" (standard input) is not supported");
  return resolveDataFile(h.path, "line " + std::to_string(line), name, h.allowOutsideData);
}

std::vector<std::string> patternFiles(const Header& h, const Layout& l, const Field& f,
                                      const std::vector<std::string>& words, int& subdim) {
  auto pattern = parseNamePattern(words[0]);
  long long lo = 0, hi = 0, step = 0;
  if (!pattern || !parseInt(words[1], lo) || !parseInt(words[2], hi) || !parseInt(words[3], step))
    badInput(at(h, f.line), "data file: expected \"pattern min max step [subdim]\" with one %d "
                            "in the pattern, got " + quoteText(f.value, '"'));
  const long long limit = 1000000000;  // keeps the arithmetic below from overflowing
  if (std::max({std::llabs(lo), std::llabs(hi), std::llabs(step)}) > limit)
    badInput(at(h, f.line), "data file: min, max and step must lie within +-" +
                                std::to_string(limit));
  if (step == 0 || (step > 0 && hi < lo) || (step < 0 && hi > lo))
    badInput(at(h, f.line), "data file: step " + std::to_string(step) + " never goes from " +
                                std::to_string(lo) + " to " + std::to_string(hi));
  subdim = words.size() == 5 ? parseSubdim(h, f, words[4], l.dimension) : l.dimension - 1;
  checkFileCount(h, l, f.line, static_cast<uint64_t>((hi - lo) / step) + 1, subdim);
  // Locating as we go stops at the first missing file instead of first
  // building every name a huge (but consistent) header implies.
  std::vector<std::string> paths;
  for (long long n = lo; step > 0 ? n <= hi : n >= hi; n += step)
    paths.push_back(locateDataFile(h, f.line, formatName(*pattern, n)));
  return paths;
}

bool looksLikePattern(const std::vector<std::string>& words) {
  long long n = 0;
  return (words.size() == 4 || words.size() == 5) && words[0].find('%') != std::string::npos &&
         parseInt(words[1], n) && parseInt(words[2], n) && parseInt(words[3], n);
}

DataFiles findDataFiles(const Header& h, const Layout& l) {
  DataFiles d;
  const Field* f = findField(h, "data file");
  if (!f) {
    if (!h.dataOffset)
      badInput(h.path, "no data: the header has no \"data file\" field and no blank line "
                       "followed by attached data");
    d.subdim = l.dimension;
    return d;
  }
  d.line = f->line;
  auto words = vf::words(f->value);
  if (words.empty()) badInput(at(h, f->line), "data file is empty");
  if (isListDataFile(f->value) && words.size() <= 2) {
    d.subdim = words.size() == 2 ? parseSubdim(h, *f, words[1], l.dimension) : l.dimension - 1;
    checkFileCount(h, l, f->line, h.listedFiles.size(), d.subdim);
    for (const auto& n : h.listedFiles) d.paths.push_back(locateDataFile(h, f->line, n));
  } else if (looksLikePattern(words)) {
    d.paths = patternFiles(h, l, *f, words, d.subdim);
  } else {
    d.subdim = l.dimension;
    d.paths.push_back(locateDataFile(h, f->line, f->value));  // a lone name may contain spaces
  }
  return d;
}

// ---------------------------------------------------------------- decoding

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

void readSamples(const Header& h, const Layout& l, const DataFiles& files,
                 std::vector<float>& values, size_t total) {
  if (files.paths.empty()) {
    size_t off = *h.dataOffset;
    Chunk attached{h.bytes.data() + off, h.bytes.size() - off, h.path, off,
                   static_cast<size_t>(h.lastLine) + 1};
    decodeChunk(attached, l, total, Output{{values, total, attached.file}, 0});
    return;
  }
  const size_t perFile = total / files.paths.size();
  for (size_t i = 0; i < files.paths.size(); ++i) {
    auto bytes = readFileBytes(files.paths[i]);
    decodeChunk({bytes.data(), bytes.size(), files.paths[i], 0, 1}, l, perFile,
                Output{{values, total, h.path}, i * perFile});
  }
}

}  // namespace

VoxelData loadNrrd(const std::string& path, const LoadOptions& options) {
  Header header = readHeader(path);
  header.allowOutsideData = options.allowOutsideData;
  Layout layout = parseLayout(header);
  const int first = firstSpatialAxis(layout);
  const std::array<uint64_t, 3> dims{layout.sizes[first], layout.sizes[first + 1],
                                     layout.sizes[first + 2]};
  checkDimensions(at(header, requireField(header, "sizes").line), dims);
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
  readSamples(header, layout, files, v.values, v.voxelCount());
  return v;
}

}  // namespace vf
