// The format-neutral result of every volume loader, and the helpers loaders
// share: decoding typed samples, refusing absurd sizes before allocating, and
// inflating zlib/gzip streams. Nothing here includes OpenVDB, so loaders stay
// cheap to compile; volume.cpp turns a VoxelData into the OpenVDB grid.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <openvdb/math/Mat3.h>
#include <openvdb/math/Vec3.h>

#include "core/limits.h"

namespace vf {

enum class ScalarType { UInt8, Int8, UInt16, Int16, UInt32, Int32, UInt64, Int64, Float32, Float64 };
enum class Endian { Little, Big };

size_t scalarSize(ScalarType t);
const char* scalarName(ScalarType t);  // "uint8", "int16", "float32", ...
// The type scalarName() calls `name`; false when it names none.
bool parseScalarName(const std::string& name, ScalarType& out);
bool isInteger(ScalarType t);
// The representable range of an integer type (used for normalisation, as the
// thesis's VolumeManager does); for floating types returns {0,0}.
std::array<double, 2> integerRange(ScalarType t);
Endian hostEndian();

struct VoxelData {
  std::array<size_t, 3> dims{0, 0, 0};                 // x fastest in `values`
  openvdb::math::Vec3d spacing{1.0, 1.0, 1.0};         // world units per voxel, > 0
  openvdb::math::Vec3d origin{0.0, 0.0, 0.0};          // world position of voxel (0,0,0)
  openvdb::math::Mat3d direction = openvdb::math::Mat3d::identity();  // column i: unit world direction of index axis i
  ScalarType type = ScalarType::Float32;               // type stored in the file
  // Values after any rescale the format defines (NIfTI scl_slope/inter).
  std::vector<float> values;
  // Range used for normalising to 0..1: the type's range (through the
  // rescale) for integer files, the data range for floating-point files.
  // Loaders may leave this {0,0}; finaliseRanges() fills it in.
  std::array<double, 2> formatRange{0.0, 0.0};
  std::string source;  // file the data came from, for messages
  // The world frame the file states: "LPS" (DICOM, ITK, MetaImage, and the
  // default when a format says nothing), "RAS" (NIfTI) or "LAS". Pictures
  // are oriented in LPS, so +z is superior and -y anterior for every format.
  std::string space = "LPS";
  // The file's own key/value pairs (NRRD "key:=value" lines, e.g. 3D
  // Slicer's SegmentN_Name); empty for formats that have none.
  std::map<std::string, std::string> metadata;

  size_t voxelCount() const { return dims[0] * dims[1] * dims[2]; }
  // The same grid as `o` (dims, spacing, origin, direction, frame), for a
  // volume made from another: its labels, their indicator.
  void copyGrid(const VoxelData& o) {
    dims = o.dims;
    spacing = o.spacing;
    origin = o.origin;
    direction = o.direction;
    space = o.space;
  }
};

// The rotation taking coordinates of `space` ("LPS", "RAS", "LAS") to LPS.
inline openvdb::math::Mat3d spaceToLps(const std::string& space) {
  openvdb::math::Mat3d m = openvdb::math::Mat3d::identity();
  if (space == "RAS") m[0][0] = m[1][1] = -1.0;
  if (space == "LAS") m[1][1] = -1.0;
  return m;
}

// Limit on voxels a loader may allocate: 2^31 (8 GiB as floats) by default.
constexpr uint64_t kMaxVoxels = uint64_t(1) << 31;

// Throws BadInput naming the file when dims are zero or the volume would not
// fit in memory, stating how much it would need. Call before allocating.
void checkDimensions(const std::string& file, const std::array<uint64_t, 3>& dims);
// checkDimensions, then the bytes `dims` samples of `type` occupy (cannot
// overflow once the dimensions passed).
uint64_t sampleBytes(const std::string& file, const std::array<uint64_t, 3>& dims, ScalarType type);

// How stored samples are written, for the smallest file that can hold them.
enum class Storage {
  Raw,      // the bytes themselves
  Deflate,  // zlib/gzip: deflate cannot compress better than 1032:1
  Hex,      // two digits per byte
  Base64,   // four characters per three bytes
};
// The fewest stored bytes that can hold `decodedBytes` bytes stored as `s`.
uint64_t minStoredBytes(Storage s, uint64_t decodedBytes);
// ASCII samples need at least one digit and one separator each.
inline uint64_t minAsciiBytes(uint64_t samples) { return samples ? 2 * samples - 1 : 0; }
// "Check the file can hold the data before allocating": throws BadInput
// naming `file` when `available` stored bytes are fewer than `minimum`;
// `what` says what needs them ("DimSize x float32 (8589934592 bytes) as gzip").
void checkStoredSize(const std::string& file, uint64_t available, uint64_t minimum,
                     const std::string& what);

// Decodes `count` samples of `type` in byte order `endian` from `bytes` into
// floats, multiplying by slope and adding intercept.
void decodeSamples(const uint8_t* bytes, size_t count, ScalarType type, Endian endian,
                   float* out, double slope = 1.0, double intercept = 0.0);

// Inflates a zlib (or, with gzip=true, a gzip) stream. When expectedSize is
// non-zero, a stream that inflates to a different size is an error, and so
// is one too short to inflate that far (checked before allocating).
std::vector<uint8_t> inflateStream(const std::string& file, const uint8_t* data, size_t size,
                                   size_t expectedSize, bool gzip);
// Inflates at most the first `want` bytes of a gzip stream (fewer when it
// ends sooner), so a header can be read before the whole image is inflated.
std::vector<uint8_t> inflatePrefix(const std::string& file, const uint8_t* data, size_t size,
                                   size_t want);
// True when the bytes start with the gzip magic number.
bool looksGzipped(const uint8_t* data, size_t size);
// The inflated size a gzip trailer records (mod 2^32); throws BadInput when
// the stream is too short to have a trailer. Comparing it with the size a
// header promises stops a wrong header from inflating gigabytes first.
uint32_t gzipTrailerSize(const std::string& file, const uint8_t* data, size_t size);

// Where a loader's samples go when they come in chunks: the volume is
// allocated only when the first chunk has proved its data is there, so a
// small file whose header lies about huge sizes fails without first
// claiming gigabytes.
struct LazySamples {
  std::vector<float>& values;
  size_t total;
  std::string file;  // named when the allocation is over --max-memory
  const ResourceLimits& limits;
  float* at(size_t offset);
};

// Sizes `values` to `total` float samples after checking them against
// limits' --max-memory (BadInput naming `file` and the size when over it).
void allocateSamples(std::vector<float>& values, size_t total, const std::string& file,
                     const ResourceLimits& limits);

// Sets v.direction to the unit columns of m and multiplies v.spacing by the
// column lengths, so index-to-world stays exact while `direction` is a
// rotation. Returns "" or the problem ("axis 1 has zero length", "axes are
// parallel") for the caller to report with its own location.
std::string applyDirectionColumns(VoxelData& v, openvdb::math::Mat3d m);

// Reads exactly `count` whitespace-separated numbers from NUL-terminated
// `text` into out. Returns "" or the problem (a value that is not a number,
// too many or too few values, counted against `holder`, e.g. "DimSize") for
// the caller to report with its own location.
std::string parseAsciiSamples(const char* text, size_t count, float* out, const std::string& holder);

// Fills formatRange when unset and checks values for NaN/Inf.
void finaliseRanges(VoxelData& v);

}  // namespace vf
