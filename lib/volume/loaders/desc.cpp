// Loader for ".desc" description files: a few `key: value` lines naming a
// headerless raw file beside them and saying how to read it (the thesis
// prototype's way of loading raw scans). The format is specified in
// docs/desc-format.md; keep the two in step.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/checked.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/loaders.h"

namespace vf {

namespace {

const char* const kKnownKeys = "file, dims, type, endian, spacing, origin, header, compression";

enum class Compression { None, Gzip, Zlib };

struct Entry {
  std::string value;
  int line = 0;
};

struct Desc {
  std::string rawFile;
  int fileLine = 0;
  std::array<uint64_t, 3> dims{};
  ScalarType type = ScalarType::UInt8;
  Endian endian = Endian::Little;
  openvdb::math::Vec3d spacing{1.0, 1.0, 1.0};
  openvdb::math::Vec3d origin{0.0, 0.0, 0.0};
  uint64_t header = 0;
  Compression compression = Compression::None;
};

bool isKnownKey(const std::string& key) {
  static const char* const keys[] = {"file", "dims", "type", "endian",
                                     "spacing", "origin", "header", "compression"};
  return std::find(std::begin(keys), std::end(keys), key) != std::end(keys);
}

std::string where(const std::string& key, int line) {
  return "line " + std::to_string(line) + " (" + key + ")";
}

// Splits the text into key → value, rejecting malformed, unknown and
// repeated keys so a typo cannot silently fall back to a default.
std::map<std::string, Entry> parseLines(const std::string& file, const std::string& text) {
  std::map<std::string, Entry> entries;
  std::istringstream in(text);
  std::string raw;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string content = trim(raw.substr(0, raw.find('#')));
    if (content.empty()) continue;
    const size_t colon = content.find(':');
    if (colon == std::string::npos)
      badInput(file, "line " + std::to_string(line) + ": expected \"key: value\", got \"" +
                         content + "\"");
    const std::string key = lower(trim(content.substr(0, colon)));
    const std::string value = trim(content.substr(colon + 1));
    if (!isKnownKey(key))
      badInput(file, "line " + std::to_string(line) + ": unknown key \"" + key +
                         "\" (known keys: " + kKnownKeys + ")");
    if (entries.count(key))
      badInput(file, where(key, line) + ": key repeats line " +
                         std::to_string(entries[key].line));
    if (value.empty()) badInput(file, where(key, line) + ": value is empty");
    entries[key] = {value, line};
  }
  return entries;
}

double parseNumber(const std::string& file, const std::string& key, const Entry& e,
                   const std::string& word) {
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (end != word.c_str() + word.size() || !std::isfinite(v))
    badInput(file, where(key, e.line) + ": \"" + word + "\" is not a number");
  return v;
}

uint64_t parseCount(const std::string& file, const std::string& key, const Entry& e,
                    const std::string& word) {
  const bool digits = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(word.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE)
    badInput(file, where(key, e.line) + ": \"" + word + "\" is not a whole number >= 0");
  return v;
}

std::vector<std::string> expectWords(const std::string& file, const std::string& key,
                                     const Entry& e, size_t n) {
  auto w = words(e.value);
  if (w.size() != n)
    badInput(file, where(key, e.line) + ": expected " + std::to_string(n) + " values, got " +
                       std::to_string(w.size()) + " (\"" + e.value + "\")");
  return w;
}

openvdb::math::Vec3d parseVec3(const std::string& file, const std::string& key, const Entry& e) {
  auto w = expectWords(file, key, e, 3);
  openvdb::math::Vec3d v;
  for (int i = 0; i < 3; ++i) v[i] = parseNumber(file, key, e, w[i]);
  return v;
}

// The project's own type names, and C's names for the two floating types.
ScalarType parseType(const std::string& file, const Entry& e) {
  const std::string name = lower(e.value);
  ScalarType t = ScalarType::UInt8;
  if (name == "float") return ScalarType::Float32;
  if (name == "double") return ScalarType::Float64;
  if (!parseScalarName(name, t))
    badInput(file, where("type", e.line) + ": unknown type \"" + e.value +
                       "\" (known: uint8 int8 uint16 int16 uint32 int32 uint64 int64 "
                       "float32 float64 float double)");
  return t;
}

Endian parseEndian(const std::string& file, const Entry& e) {
  const std::string v = lower(e.value);
  if (v == "little") return Endian::Little;
  if (v == "big") return Endian::Big;
  badInput(file, where("endian", e.line) + ": \"" + e.value + "\" is not little or big");
}

Compression parseCompression(const std::string& file, const Entry& e) {
  const std::string v = lower(e.value);
  if (v == "none") return Compression::None;
  if (v == "gzip") return Compression::Gzip;
  if (v == "zlib") return Compression::Zlib;
  badInput(file, where("compression", e.line) + ": \"" + e.value +
                     "\" is not none, gzip or zlib");
}

const Entry& required(const std::string& file, const std::map<std::string, Entry>& entries,
                      const std::string& key, const std::string& why) {
  auto it = entries.find(key);
  if (it == entries.end()) badInput(file, "missing required key \"" + key + "\" (" + why + ")");
  return it->second;
}

void readDims(const std::string& file, const Entry& e, Desc& d) {
  auto w = expectWords(file, "dims", e, 3);
  for (int i = 0; i < 3; ++i) d.dims[i] = parseCount(file, "dims", e, w[i]);
  checkDimensions(file + " " + where("dims", e.line), d.dims);
}

void readSpacing(const std::string& file, const Entry& e, Desc& d) {
  d.spacing = parseVec3(file, "spacing", e);
  for (int i = 0; i < 3; ++i)
    if (!(d.spacing[i] > 0.0))
      badInput(file, where("spacing", e.line) + ": spacing must be positive, got " +
                         std::to_string(d.spacing[i]));
}

uint64_t payloadBytes(const Desc& d) {
  return d.dims[0] * d.dims[1] * d.dims[2] * scalarSize(d.type);
}

Desc interpret(const std::string& file, const std::map<std::string, Entry>& entries) {
  Desc d;
  d.rawFile = required(file, entries, "file", "the raw data file").value;
  d.fileLine = entries.at("file").line;
  readDims(file, required(file, entries, "dims", "three voxel counts, x y z"), d);
  d.type = parseType(file, required(file, entries, "type", "the sample type, e.g. uint8"));
  auto endian = entries.find("endian");
  if (endian != entries.end()) d.endian = parseEndian(file, endian->second);
  else if (scalarSize(d.type) > 1)
    badInput(file, std::string("missing required key \"endian\" (little or big): type ") +
                       scalarName(d.type) + " is wider than one byte");
  if (entries.count("spacing")) readSpacing(file, entries.at("spacing"), d);
  if (entries.count("origin")) d.origin = parseVec3(file, "origin", entries.at("origin"));
  if (entries.count("header"))
    d.header = parseCount(file, "header", entries.at("header"), entries.at("header").value);
  if (entries.count("compression"))
    d.compression = parseCompression(file, entries.at("compression"));
  if (!checkedAdd(d.header, payloadBytes(d)))
    badInput(file, where("header", entries.at("header").line) + ": header size " +
                       std::to_string(d.header) + " is too large");
  return d;
}


// Size is checked before reading so a lying header fails fast and clearly.
void checkRawSize(const std::string& descFile, const std::string& raw, const Desc& d) {
  namespace fs = std::filesystem;
  const uint64_t need = d.header + payloadBytes(d);
  const uint64_t have = fs::file_size(raw);
  if (have == need) return;
  std::ostringstream o;
  o << "raw file " << raw << " is too " << (have < need ? "short" : "long") << ": expected "
    << need << " bytes (";
  if (d.header) o << d.header << " header + ";
  o << d.dims[0] << " x " << d.dims[1] << " x " << d.dims[2] << " " << scalarName(d.type)
    << "), found " << have;
  badInput(descFile, o.str());
}

std::string sizeMismatch(const Desc& d, const std::string& found) {
  std::ostringstream o;
  o << "expected " << d.header + payloadBytes(d) << " bytes (";
  if (d.header) o << d.header << " header + ";
  o << d.dims[0] << " x " << d.dims[1] << " x " << d.dims[2] << " " << scalarName(d.type)
    << ") after decompression, " << found;
  return o.str();
}

// The gzip trailer records the inflated size (mod 2^32): checking it first
// stops a wrong dims line from allocating gigabytes for a small file. A zlib
// stream records no size; inflateStream refuses one too short for the size
// before allocating, and one that inflates to more as it comes.
std::vector<uint8_t> inflatePayload(const std::string& raw, const std::vector<uint8_t>& bytes,
                                    const Desc& d) {
  const size_t need = size_t(d.header + payloadBytes(d));
  if (d.compression == Compression::Gzip) {
    if (!looksGzipped(bytes.data(), bytes.size()))
      badInput(raw, "corrupt compressed data: \"compression: gzip\" but the file does not "
                    "start with the gzip signature");
    const uint32_t recorded = gzipTrailerSize(raw, bytes.data(), bytes.size());
    if (recorded != uint32_t(need))
      badInput(raw, sizeMismatch(d, "the gzip trailer records " + std::to_string(recorded) +
                                        " (wrong dims/type/header, or a truncated or "
                                        "corrupt file)"));
    return inflateStream(raw, bytes.data(), bytes.size(), need, true);
  }
  try {
    return inflateStream(raw, bytes.data(), bytes.size(), need, false);
  } catch (const Error& e) {
    throw Error(e.kind(), std::string(e.what()) + " (" + sizeMismatch(d, "as the dims say") + ")");
  }
}

std::vector<uint8_t> readPayload(const std::string& descFile, const Desc& d, const LoadOptions& options) {
  const std::string raw =
      resolveDataFile(descFile, where("file", d.fileLine), d.rawFile, options.allowOutsideData);
  if (d.compression == Compression::None) checkRawSize(descFile, raw, d);
  std::vector<uint8_t> bytes = readFileBytes(raw, options.limits);
  return d.compression == Compression::None ? bytes : inflatePayload(raw, bytes, d);
}

}  // namespace

VoxelData loadDesc(const std::string& path, const LoadOptions& options) {
  const Desc d = interpret(path, parseLines(path, readFileText(path, options.limits)));
  const std::vector<uint8_t> bytes = readPayload(path, d, options);
  VoxelData v;
  v.source = path;
  v.dims = {size_t(d.dims[0]), size_t(d.dims[1]), size_t(d.dims[2])};
  v.spacing = d.spacing;
  v.origin = d.origin;
  v.type = d.type;
  allocateSamples(v.values, v.voxelCount(), v.source, options.limits);
  decodeSamples(bytes.data() + d.header, v.voxelCount(), d.type, d.endian, v.values.data());
  return v;
}

}  // namespace vf
