#include "volume/voxel_data.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include <zlib.h>

#include "core/checked.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/text.h"

namespace vf {

size_t scalarSize(ScalarType t) {
  switch (t) {
    case ScalarType::UInt8: case ScalarType::Int8: return 1;
    case ScalarType::UInt16: case ScalarType::Int16: return 2;
    case ScalarType::UInt32: case ScalarType::Int32: case ScalarType::Float32: return 4;
    case ScalarType::UInt64: case ScalarType::Int64: case ScalarType::Float64: return 8;
  }
  return 0;
}

const char* scalarName(ScalarType t) {
  switch (t) {
    case ScalarType::UInt8: return "uint8";
    case ScalarType::Int8: return "int8";
    case ScalarType::UInt16: return "uint16";
    case ScalarType::Int16: return "int16";
    case ScalarType::UInt32: return "uint32";
    case ScalarType::Int32: return "int32";
    case ScalarType::UInt64: return "uint64";
    case ScalarType::Int64: return "int64";
    case ScalarType::Float32: return "float32";
    case ScalarType::Float64: return "float64";
  }
  return "?";
}

bool parseScalarName(const std::string& name, ScalarType& out) {
  for (ScalarType t : {ScalarType::UInt8, ScalarType::Int8, ScalarType::UInt16, ScalarType::Int16,
                       ScalarType::UInt32, ScalarType::Int32, ScalarType::UInt64,
                       ScalarType::Int64, ScalarType::Float32, ScalarType::Float64})
    if (name == scalarName(t)) { out = t; return true; }
  return false;
}

bool isInteger(ScalarType t) { return t != ScalarType::Float32 && t != ScalarType::Float64; }

std::array<double, 2> integerRange(ScalarType t) {
  switch (t) {
    case ScalarType::UInt8: return {0.0, 255.0};
    case ScalarType::Int8: return {-128.0, 127.0};
    case ScalarType::UInt16: return {0.0, 65535.0};
    case ScalarType::Int16: return {-32768.0, 32767.0};
    case ScalarType::UInt32: return {0.0, 4294967295.0};
    case ScalarType::Int32: return {-2147483648.0, 2147483647.0};
    case ScalarType::UInt64: return {0.0, 18446744073709551615.0};
    case ScalarType::Int64: return {-9223372036854775808.0, 9223372036854775807.0};
    default: return {0.0, 0.0};
  }
}

Endian hostEndian() {
  const uint16_t probe = 1;
  uint8_t first;
  std::memcpy(&first, &probe, 1);
  return first == 1 ? Endian::Little : Endian::Big;
}

void checkDimensions(const std::string& file, const std::array<uint64_t, 3>& dims) {
  for (int i = 0; i < 3; ++i)
    if (dims[i] == 0) badInput(file, "dimension " + std::to_string(i) + " is zero");
  const auto product = checkedProduct({dims[0], dims[1], dims[2]});
  if (!product || *product > kMaxVoxels) {
    // For the message only: long double holds any product of three uint64.
    const long double count = static_cast<long double>(dims[0]) * dims[1] * dims[2];
    std::ostringstream msg;
    msg << "dimensions " << dims[0] << " x " << dims[1] << " x " << dims[2]
        << " are too large: loading would need " << std::fixed;
    msg.precision(1);
    msg << static_cast<double>(count * 4.0L / (1024.0L * 1024.0L * 1024.0L))
        << " GiB (limit " << (kMaxVoxels * 4 >> 30) << " GiB)";
    badInput(file, msg.str());
  }
}

void allocateSamples(std::vector<float>& values, size_t total, const std::string& file,
                     const ResourceLimits& limits) {
  limits.checkMemory(file + ": " + std::to_string(total) + " samples as floats", 4.0 * double(total), "");
  values.resize(total);
}

float* LazySamples::at(size_t offset) {
  if (values.empty()) allocateSamples(values, total, file, limits);
  return values.data() + offset;
}

uint64_t sampleBytes(const std::string& file, const std::array<uint64_t, 3>& dims, ScalarType type) {
  checkDimensions(file, dims);
  return dims[0] * dims[1] * dims[2] * scalarSize(type);  // <= 2^31 * 8
}

uint64_t minStoredBytes(Storage s, uint64_t n) {
  switch (s) {
    case Storage::Raw: return n;
    case Storage::Deflate: return n / 1032;
    case Storage::Hex: return n > UINT64_MAX / 2 ? UINT64_MAX : 2 * n;
    case Storage::Base64: return n / 3 * 4 + (n % 3 ? 2 + (n % 3 == 2) : 0);
  }
  return n;
}

void checkStoredSize(const std::string& file, uint64_t available, uint64_t minimum,
                     const std::string& what) {
  if (available < minimum)
    badInput(file, "data truncated: " + what + " needs at least " + std::to_string(minimum) +
                       " bytes of stored data, but only " + std::to_string(available) +
                       " are there");
}

namespace {
template <typename T>
void decodeTyped(const uint8_t* bytes, size_t count, bool swap, float* out, double slope,
                 double intercept) {
  const bool identity = slope == 1.0 && intercept == 0.0;
  for (size_t i = 0; i < count; ++i) {
    uint8_t buf[sizeof(T)];
    std::memcpy(buf, bytes + i * sizeof(T), sizeof(T));
    if (swap)
      for (size_t a = 0, b = sizeof(T) - 1; a < b; ++a, --b) std::swap(buf[a], buf[b]);
    T v;
    std::memcpy(&v, buf, sizeof(T));
    out[i] = identity ? static_cast<float>(v)
                      : static_cast<float>(static_cast<double>(v) * slope + intercept);
  }
}
}  // namespace

void decodeSamples(const uint8_t* bytes, size_t count, ScalarType type, Endian endian,
                   float* out, double slope, double intercept) {
  const bool swap = endian != hostEndian() && scalarSize(type) > 1;
  switch (type) {
    case ScalarType::UInt8: return decodeTyped<uint8_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Int8: return decodeTyped<int8_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::UInt16: return decodeTyped<uint16_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Int16: return decodeTyped<int16_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::UInt32: return decodeTyped<uint32_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Int32: return decodeTyped<int32_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::UInt64: return decodeTyped<uint64_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Int64: return decodeTyped<int64_t>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Float32: return decodeTyped<float>(bytes, count, swap, out, slope, intercept);
    case ScalarType::Float64: return decodeTyped<double>(bytes, count, swap, out, slope, intercept);
  }
}

bool looksGzipped(const uint8_t* data, size_t size) {
  return size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
}

uint32_t gzipTrailerSize(const std::string& file, const uint8_t* data, size_t size) {
  if (size < 18) badInput(file, "gzip stream is truncated (" + std::to_string(size) + " bytes)");
  const uint8_t* t = data + size - 4;
  return uint32_t(t[0]) | uint32_t(t[1]) << 8 | uint32_t(t[2]) << 16 | uint32_t(t[3]) << 24;
}

std::vector<uint8_t> inflatePrefix(const std::string& file, const uint8_t* data, size_t size,
                                   size_t want) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 16) != Z_OK) internalError("zlib init failed");
  std::vector<uint8_t> out(want);
  zs.next_in = const_cast<Bytef*>(data);
  zs.avail_in = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(want);
  int ret = Z_OK;
  while (zs.avail_out > 0 && ret == Z_OK) ret = inflate(&zs, Z_SYNC_FLUSH);
  const std::string why = zs.msg ? zs.msg : "invalid data";
  out.resize(zs.total_out);
  inflateEnd(&zs);
  if (ret != Z_OK && ret != Z_STREAM_END && ret != Z_BUF_ERROR)
    badInput(file, "corrupt compressed data (gzip): " + why);
  return out;
}

std::vector<uint8_t> inflateStream(const std::string& file, const uint8_t* data, size_t size,
                                   size_t expectedSize, bool gzip) {
  if (expectedSize)
    checkStoredSize(file, size, minStoredBytes(Storage::Deflate, expectedSize),
                    std::to_string(expectedSize) + " bytes of " + (gzip ? "gzip" : "zlib") +
                        "-compressed data");
  z_stream zs{};
  if (inflateInit2(&zs, gzip ? 15 + 16 : 15) != Z_OK) internalError("zlib init failed");
  std::vector<uint8_t> out(expectedSize ? expectedSize : std::max<size_t>(size * 4, 1024));
  zs.next_in = const_cast<Bytef*>(data);
  zs.avail_in = 0;
  size_t consumed = 0;
  int ret = Z_OK;
  while (true) {
    if (zs.avail_in == 0 && consumed < size) {
      uInt chunk = static_cast<uInt>(std::min<size_t>(size - consumed, 1u << 30));
      zs.next_in = const_cast<Bytef*>(data + consumed);
      zs.avail_in = chunk;
      consumed += chunk;
    }
    if (zs.total_out >= out.size()) {
      if (expectedSize) {
        // Full: the stream must end here, else it holds more than promised.
        uint8_t probe;
        zs.next_out = &probe;
        zs.avail_out = 1;
        ret = inflate(&zs, Z_NO_FLUSH);
        if (ret == Z_STREAM_END && zs.avail_out == 1) break;
        inflateEnd(&zs);
        if (ret == Z_OK || ret == Z_STREAM_END || ret == Z_BUF_ERROR)
          badInput(file, "compressed data inflates to more than the " + std::to_string(expectedSize) +
                             " bytes the header says");
        badInput(file, std::string("corrupt compressed data (") + (gzip ? "gzip" : "zlib") + ")");
      }
      out.resize(out.size() * 2);
    }
    size_t room = out.size() - zs.total_out;
    zs.next_out = out.data() + zs.total_out;
    zs.avail_out = static_cast<uInt>(std::min<size_t>(room, 1u << 30));
    ret = inflate(&zs, Z_NO_FLUSH);
    if (ret == Z_STREAM_END) break;
    if (ret == Z_BUF_ERROR && zs.avail_in == 0 && consumed >= size) break;
    if (ret != Z_OK && ret != Z_BUF_ERROR) {
      std::string why = zs.msg ? zs.msg : "invalid data";
      inflateEnd(&zs);
      badInput(file, std::string("corrupt compressed data (") + (gzip ? "gzip" : "zlib") +
                         "): " + why);
    }
  }
  size_t produced = zs.total_out;
  inflateEnd(&zs);
  if (ret != Z_STREAM_END)
    badInput(file, std::string("compressed data ends early (") + (gzip ? "gzip" : "zlib") +
                       " stream truncated after " + std::to_string(produced) + " bytes)");
  if (expectedSize && produced != expectedSize)
    badInput(file, "compressed data inflates to " + std::to_string(produced) +
                       " bytes, header says " + std::to_string(expectedSize));
  out.resize(produced);
  return out;
}

std::string applyDirectionColumns(VoxelData& v, openvdb::math::Mat3d m) {
  for (int i = 0; i < 3; ++i) {
    const double len = m.col(i).length();
    if (!(len > 1e-12) || !std::isfinite(len)) return "axis " + std::to_string(i) + " has zero or non-finite length";
    m.setCol(i, m.col(i) / len);
    v.spacing[i] *= len;
  }
  if (std::abs(m.det()) < 1e-6) return "is singular (axis directions are parallel)";
  v.direction = m;
  return "";
}

std::string parseAsciiSamples(const char* s, size_t count, float* out, const std::string& holder) {
  size_t n = 0;
  while (true) {
    while (std::isspace(static_cast<unsigned char>(*s))) ++s;
    if (!*s) break;
    char* end = nullptr;
    const double d = std::strtod(s, &end);
    if (end == s) {
      // Only the offending word, cleaned: the rest of the text may span
      // lines or be binary (found by fuzz_mha), and messages are one line.
      size_t len = 0;
      while (s[len] && !std::isspace(static_cast<unsigned char>(s[len])) && len < 20) ++len;
      return "ASCII data value " + std::to_string(n) + " is not a number: " +
             quoteText(std::string_view(s, len), '"');
    }
    if (n == count) return "ASCII data has more values than " + holder + " holds (" + std::to_string(count) + ")";
    out[n++] = static_cast<float>(d);
    s = end;
  }
  if (n != count)
    return "ASCII data truncated: " + std::to_string(n) + " values, " + holder + " needs " + std::to_string(count);
  return "";
}

void finaliseRanges(VoxelData& v) {
  if (v.values.size() != v.voxelCount())
    internalError(v.source + ": loader produced " + std::to_string(v.values.size()) +
                  " values for " + std::to_string(v.voxelCount()) + " voxels");
  for (float x : v.values)
    if (!std::isfinite(x)) badInput(v.source, "contains NaN or infinite values");
  for (int i = 0; i < 3; ++i)
    if (!(v.spacing[i] > 0.0) || !std::isfinite(v.spacing[i]))
      badInput(v.source, "voxel spacing along axis " + std::to_string(i) +
                             " must be positive, got " + formatNumber(v.spacing[i]));
  if (v.formatRange[0] == 0.0 && v.formatRange[1] == 0.0) {
    if (isInteger(v.type)) {
      v.formatRange = integerRange(v.type);
    } else {
      float lo = std::numeric_limits<float>::max(), hi = -lo;
      for (float x : v.values) { lo = std::min(lo, x); hi = std::max(hi, x); }
      v.formatRange = {lo, hi};
    }
  }
  if (!(v.formatRange[1] > v.formatRange[0])) v.formatRange[1] = v.formatRange[0] + 1.0;
}

}  // namespace vf
