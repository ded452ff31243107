// NIfTI-1 loader: single-file .nii and .nii.gz ("n+1"), and the older
// header/image pair .hdr + .img ("ni1"), either of which may be gzipped.
//
// Geometry follows the NIfTI-1 rules for choosing a transform: the sform
// (srow_x/y/z) when sform_code > 0, else the qform (quaternion, qfac and
// offsets) when qform_code > 0, else pixdim alone with a zero origin. The
// world frame of the first two is RAS+: +x towards the subject's Right, +y
// Anterior, +z Superior. DICOM/ITK (and so MetaImage) use LPS+, so a NIfTI
// file and an MHA of the same scan differ by negated x and y; we report the
// file's own frame and convert nothing. Spacing is in the file's units
// (xyzt_units, normally mm) and is not converted either.
//
// Values are rescaled by scl_slope/scl_inter when the slope is non-zero and
// the pair is not the identity (1, 0). For integer types formatRange is then
// the type's range mapped through the same rescale (sorted, since a negative
// slope swaps the ends), so normalisation still spans the whole format as it
// does for unscaled files; for float types the data range is used as usual.
//
// Not supported (BadInput naming the problem): NIfTI-2, complex, RGB/RGBA,
// binary and 128-bit types, more than three non-trivial dimensions.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/text.h"
#include "core/file_io.h"
#include "volume/loaders/loaders.h"

namespace vf {

namespace {

constexpr size_t kHeaderSize = 348;

// Byte offsets of the header fields we read (NIfTI-1, nifti1.h).
enum Offset : size_t {
  kSizeofHdr = 0, kDim = 40, kDatatype = 70, kBitpix = 72, kPixdim = 76, kVoxOffset = 108,
  kSclSlope = 112, kSclInter = 116, kQformCode = 252, kSformCode = 254, kQuatern = 256,
  kQoffset = 268, kSrow = 280, kMagic = 344
};

// Reads fixed-offset fields of a header in the file's byte order.
class HeaderView {
 public:
  HeaderView(const uint8_t* bytes, bool swap) : bytes_(bytes), swap_(swap) {}
  int16_t i16(size_t at) const { return get<int16_t>(at); }
  int32_t i32(size_t at) const { return get<int32_t>(at); }
  float f32(size_t at) const { return get<float>(at); }

 private:
  template <typename T>
  T get(size_t at) const {
    uint8_t buf[sizeof(T)];
    std::memcpy(buf, bytes_ + at, sizeof(T));
    if (swap_)
      for (size_t a = 0, b = sizeof(T) - 1; a < b; ++a, --b) std::swap(buf[a], buf[b]);
    T v;
    std::memcpy(&v, buf, sizeof(T));
    return v;
  }
  const uint8_t* bytes_;
  bool swap_;
};

struct DataType {
  ScalarType type;
  int bits;
};

// Supported NIfTI datatype codes; everything else gets a named refusal.
bool lookupDatatype(int code, DataType& out) {
  switch (code) {
    case 2: out = {ScalarType::UInt8, 8}; return true;
    case 256: out = {ScalarType::Int8, 8}; return true;
    case 4: out = {ScalarType::Int16, 16}; return true;
    case 512: out = {ScalarType::UInt16, 16}; return true;
    case 8: out = {ScalarType::Int32, 32}; return true;
    case 768: out = {ScalarType::UInt32, 32}; return true;
    case 1024: out = {ScalarType::Int64, 64}; return true;
    case 1280: out = {ScalarType::UInt64, 64}; return true;
    case 16: out = {ScalarType::Float32, 32}; return true;
    case 64: out = {ScalarType::Float64, 64}; return true;
    default: return false;
  }
}

std::string unsupportedDatatypeName(int code) {
  switch (code) {
    case 0: return "unknown (DT_UNKNOWN)";
    case 1: return "binary (1 bit)";
    case 32: return "complex64";
    case 128: return "RGB24";
    case 1536: return "float128";
    case 1792: return "complex128";
    case 2048: return "complex256";
    case 2304: return "RGBA32";
    default: return "not a NIfTI-1 datatype";
  }
}

std::string printable(const uint8_t* bytes, size_t n) {
  std::ostringstream o;
  for (size_t i = 0; i < n; ++i) {
    if (bytes[i] >= 32 && bytes[i] < 127 && bytes[i] != '\\') o << char(bytes[i]);
    else o << "\\x" << "0123456789abcdef"[bytes[i] >> 4] << "0123456789abcdef"[bytes[i] & 15];
  }
  return o.str();
}

// The gzip trailer records the inflated size (mod 2^32). Checking it before
// inflating means a corrupt header or a cut file cannot make us allocate
// gigabytes for a small file.
void checkGzipTrailer(const std::string& file, const std::vector<uint8_t>& gz, size_t expected) {
  const uint32_t recorded = gzipTrailerSize(file, gz.data(), gz.size());
  if (recorded != uint32_t(expected))
    badInput(file, "the header needs " + std::to_string(expected) +
                       " bytes but the gzip trailer records " + std::to_string(recorded) +
                       " (truncated or corrupt file, or wrong dims/datatype/vox_offset)");
}

std::vector<uint8_t> inflateWhole(const std::string& file, const std::vector<uint8_t>& gz,
                                  size_t expected) {
  checkGzipTrailer(file, gz, expected);
  return inflateStream(file, gz.data(), gz.size(), expected, true);
}

// The file's bytes, inflated when gzipped; `expected` is the inflated size
// the header promises.
std::vector<uint8_t> readPossiblyGzipped(const std::string& path, size_t expected,
                                         const ResourceLimits& limits) {
  std::vector<uint8_t> bytes = readFileBytes(path, limits);
  if (!looksGzipped(bytes.data(), bytes.size())) return bytes;
  return inflateWhole(path, bytes, expected);
}

struct Header {
  bool bigEndian = false;
  bool pair = false;  // "ni1": data in a separate .img file
  std::array<uint64_t, 3> dims{};
  DataType dataType{};
  double pixdim[4] = {0, 0, 0, 0};
  size_t voxOffset = 0;
  double slope = 1.0, intercept = 0.0;
  int qformCode = 0, sformCode = 0;
  double quatern[3] = {0, 0, 0}, qoffset[3] = {0, 0, 0};
  double srow[3][4] = {};
};

bool detectByteOrder(const std::string& file, const uint8_t* bytes) {
  HeaderView little(bytes, hostEndian() != Endian::Little);
  HeaderView big(bytes, hostEndian() != Endian::Big);
  if (little.i32(kSizeofHdr) == 348) return false;
  if (big.i32(kSizeofHdr) == 348) return true;
  if (little.i32(kSizeofHdr) == 540 || big.i32(kSizeofHdr) == 540)
    badInput(file, "NIfTI-2 files (sizeof_hdr 540) are not supported; convert to NIfTI-1");
  badInput(file, "not a NIfTI-1 file: sizeof_hdr (byte 0) is " +
                     std::to_string(little.i32(kSizeofHdr)) + ", expected 348");
}

void readMagic(const std::string& file, const uint8_t* bytes, Header& h) {
  const uint8_t* m = bytes + kMagic;
  if (std::memcmp(m, "n+1\0", 4) == 0) h.pair = false;
  else if (std::memcmp(m, "ni1\0", 4) == 0) h.pair = true;
  else
    badInput(file, "wrong magic \"" + printable(m, 4) +
                       "\" at byte 344, expected \"n+1\\x00\" (.nii) or \"ni1\\x00\" (.hdr/.img)");
}

void readDims(const std::string& file, const HeaderView& v, Header& h) {
  const int rank = v.i16(kDim);
  const bool trivial4d = rank == 4 && v.i16(kDim + 8) == 1;
  if (rank != 3 && !trivial4d)
    badInput(file, "dim[0] (byte 40) is " + std::to_string(rank) + " with dim[4] = " +
                       std::to_string(v.i16(kDim + 8)) +
                       "; only 3-D volumes (dim[0] = 3, or 4 with dim[4] = 1) are supported");
  for (int i = 0; i < 3; ++i) {
    const int d = v.i16(kDim + 2 * (i + 1));
    if (d <= 0)
      badInput(file, "dim[" + std::to_string(i + 1) + "] (byte " +
                         std::to_string(kDim + 2 * (i + 1)) + ") is " + std::to_string(d) +
                         ", must be positive");
    h.dims[i] = static_cast<uint64_t>(d);
  }
  checkDimensions(file, h.dims);
}

void readDatatype(const std::string& file, const HeaderView& v, Header& h) {
  const int code = v.i16(kDatatype);
  if (!lookupDatatype(code, h.dataType))
    badInput(file, "unsupported datatype code " + std::to_string(code) + " (" +
                       unsupportedDatatypeName(code) + ") at byte 70; supported: 2 uint8, "
                       "256 int8, 4 int16, 512 uint16, 8 int32, 768 uint32, 1024 int64, "
                       "1280 uint64, 16 float32, 64 float64");
  const int bitpix = v.i16(kBitpix);
  // A disagreeing bitpix means the header is inconsistent, and guessing which
  // field is right could silently misread every voxel.
  if (bitpix != 0 && bitpix != h.dataType.bits)
    badInput(file, "bitpix (byte 72) is " + std::to_string(bitpix) + " but datatype " +
                       std::to_string(code) + " (" + scalarName(h.dataType.type) + ") has " +
                       std::to_string(h.dataType.bits) + " bits");
}

void readVoxOffset(const std::string& file, const HeaderView& v, Header& h) {
  const double off = v.f32(kVoxOffset);
  const double minimum = h.pair ? 0.0 : double(kHeaderSize);
  if (!std::isfinite(off) || off < minimum || off != std::floor(off) || off > 1e15)
    badInput(file, "vox_offset (byte 108) is " + std::to_string(off) +
                       ", expected a whole number >= " + std::to_string(int(minimum)));
  h.voxOffset = static_cast<size_t>(off);
}

void readScaling(const std::string& file, const HeaderView& v, Header& h) {
  const double slope = v.f32(kSclSlope), inter = v.f32(kSclInter);
  // Per nifti1.h a zero slope means "no scaling"; many writers leave it so.
  if (slope == 0.0) return;
  if (!std::isfinite(slope) || !std::isfinite(inter))
    badInput(file, "scl_slope/scl_inter (bytes 112/116) are not finite numbers");
  h.slope = slope;
  h.intercept = inter;
}

void readGeometryFields(const HeaderView& v, Header& h) {
  for (int i = 0; i < 4; ++i) h.pixdim[i] = v.f32(kPixdim + 4 * i);
  h.qformCode = v.i16(kQformCode);
  h.sformCode = v.i16(kSformCode);
  for (int i = 0; i < 3; ++i) {
    h.quatern[i] = v.f32(kQuatern + 4 * i);
    h.qoffset[i] = v.f32(kQoffset + 4 * i);
    for (int c = 0; c < 4; ++c) h.srow[i][c] = v.f32(kSrow + 16 * i + 4 * c);
  }
}

Header parseHeader(const std::string& file, const std::vector<uint8_t>& bytes) {
  if (bytes.size() < kHeaderSize)
    badInput(file, "truncated header: a NIfTI-1 header is 348 bytes, the file holds " +
                       std::to_string(bytes.size()));
  Header h;
  h.bigEndian = detectByteOrder(file, bytes.data());
  const Endian order = h.bigEndian ? Endian::Big : Endian::Little;
  HeaderView v(bytes.data(), order != hostEndian());
  readMagic(file, bytes.data(), h);
  readDims(file, v, h);
  readDatatype(file, v, h);
  readVoxOffset(file, v, h);
  readScaling(file, v, h);
  readGeometryFields(v, h);
  return h;
}

// pixdim[1..3] as spacing; the sign carries no meaning outside the qform.
double pixdimSpacing(const std::string& file, const Header& h, int axis) {
  const double d = std::fabs(h.pixdim[axis + 1]);
  if (!(d > 0.0) || !std::isfinite(d))
    badInput(file, "pixdim[" + std::to_string(axis + 1) + "] (byte " +
                       std::to_string(kPixdim + 4 * (axis + 1)) + ") is " +
                       std::to_string(h.pixdim[axis + 1]) + ", voxel size must be positive");
  return d;
}

// The qform rotation from the quaternion (b, c, d), with a = sqrt(1-b²-c²-d²)
// as nifti1.h defines it.
openvdb::math::Mat3d quaternionRotation(const Header& h) {
  double b = h.quatern[0], c = h.quatern[1], d = h.quatern[2];
  double a2 = 1.0 - (b * b + c * c + d * d);
  double a = 0.0;
  if (a2 < 1e-7) {
    // |(b,c,d)| ≈ 1: a 180° rotation; renormalise against rounding.
    const double n = std::sqrt(b * b + c * c + d * d);
    b /= n; c /= n; d /= n;
  } else {
    a = std::sqrt(a2);
  }
  return openvdb::math::Mat3d(
      a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c),
      2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b),
      2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b);
}

// Index→world as a 3x3 (column i = world step of index axis i) and offset.
struct Affine {
  openvdb::math::Mat3d linear = openvdb::math::Mat3d::identity();
  openvdb::math::Vec3d offset{0.0, 0.0, 0.0};
  const char* source = "pixdim";
};

Affine chooseAffine(const std::string& file, const Header& h) {
  Affine t;
  if (h.sformCode > 0) {
    t.source = "sform (srow_x/y/z)";
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.linear[r][c] = h.srow[r][c];
      t.offset[r] = h.srow[r][3];
    }
    return t;
  }
  double scale[3];
  for (int a = 0; a < 3; ++a) scale[a] = pixdimSpacing(file, h, a);
  if (h.qformCode > 0) {
    t.source = "qform (quatern_b/c/d, pixdim, qoffset)";
    // pixdim[0] is qfac: -1 flips the third axis (left-handed index frame).
    const double qfac = h.pixdim[0] < 0.0 ? -1.0 : 1.0;
    const openvdb::math::Mat3d rot = quaternionRotation(h);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.linear[r][c] = rot[r][c] * scale[c] * (c == 2 ? qfac : 1.0);
    for (int r = 0; r < 3; ++r) t.offset[r] = h.qoffset[r];
    return t;
  }
  for (int a = 0; a < 3; ++a) t.linear[a][a] = scale[a];
  return t;
}

void applyGeometry(const std::string& file, const Affine& t, VoxelData& v) {
  for (int c = 0; c < 3; ++c) {
    const openvdb::math::Vec3d col(t.linear[0][c], t.linear[1][c], t.linear[2][c]);
    const double len = col.length();
    if (!(len > 0.0) || !std::isfinite(len))
      badInput(file, std::string("the ") + t.source + " gives index axis " + std::to_string(c) +
                         " zero or non-finite length");
    v.spacing[c] = len;
    for (int r = 0; r < 3; ++r) v.direction[r][c] = col[r] / len;
  }
  if (std::fabs(v.direction.det()) < 1e-6)
    badInput(file, std::string("the ") + t.source + " is degenerate (index axes are parallel)");
  for (int r = 0; r < 3; ++r)
    if (!std::isfinite(t.offset[r]))
      badInput(file, std::string("the ") + t.source + " has a non-finite origin");
  v.origin = t.offset;
}

// The rescaled type range, so normalisation covers the format as for
// unscaled integer files.
void applyScalingRange(const Header& h, VoxelData& v) {
  if (h.slope == 1.0 && h.intercept == 0.0) return;
  if (!isInteger(h.dataType.type)) return;
  const auto r = integerRange(h.dataType.type);
  double lo = r[0] * h.slope + h.intercept, hi = r[1] * h.slope + h.intercept;
  if (lo > hi) std::swap(lo, hi);
  v.formatRange = {lo, hi};
}

std::string stemPairPath(const std::string& path, const std::string& from, const std::string& to) {
  return path.substr(0, path.size() - from.size()) + to;
}

// The image file of a .hdr/.img pair: same name with .img (or .img.gz).
std::string pairedImagePath(const std::string& path) {
  namespace fs = std::filesystem;
  std::string base;
  if (endsWith(path, ".hdr.gz")) base = stemPairPath(path, ".hdr.gz", "");
  else if (endsWith(path, ".hdr")) base = stemPairPath(path, ".hdr", "");
  else
    badInput(path, "header has magic \"ni1\" (separate .hdr/.img pair) but the file is not "
                   "named .hdr, so the image file cannot be located");
  for (const char* ext : {".img", ".img.gz"})
    if (fs::exists(base + ext)) return base + ext;
  badInput(path, "image file " + base + ".img of this .hdr/.img pair not found");
}

// A .img path given directly: load through its header.
std::string headerPathFor(const std::string& path) {
  if (endsWith(path, ".img.gz")) return stemPairPath(path, ".img.gz", ".hdr");
  if (endsWith(path, ".img")) return stemPairPath(path, ".img", ".hdr");
  return path;
}

void decodeInto(const std::string& file, const Header& h, const std::vector<uint8_t>& bytes,
                const ResourceLimits& limits, VoxelData& v) {
  const size_t count = size_t(h.dims[0] * h.dims[1] * h.dims[2]);
  const size_t need = count * scalarSize(h.dataType.type);
  const size_t have = bytes.size() > h.voxOffset ? bytes.size() - h.voxOffset : 0;
  if (have < need)
    badInput(file, "truncated data: expected " + std::to_string(need) +
                       " bytes of voxels from vox_offset " + std::to_string(h.voxOffset) +
                       ", found " + std::to_string(have));
  if (have > need)
    badInput(file, "file is longer than the header says: expected " + std::to_string(need) +
                       " bytes of voxels from vox_offset " + std::to_string(h.voxOffset) +
                       ", found " + std::to_string(have) + " (dims or datatype wrong?)");
  allocateSamples(v.values, count, file, limits);
  decodeSamples(bytes.data() + h.voxOffset, count, h.dataType.type,
                h.bigEndian ? Endian::Big : Endian::Little, v.values.data(), h.slope, h.intercept);
}

size_t dataBytes(const Header& h) {
  return size_t(h.dims[0] * h.dims[1] * h.dims[2]) * scalarSize(h.dataType.type);
}

// Header and voxel bytes of a single file (.nii, .nii.gz) or of a pair.
void readSources(const std::string& path, const ResourceLimits& limits, Header& h,
                 std::vector<uint8_t>& data, std::string& dataFile) {
  std::vector<uint8_t> raw = readFileBytes(path, limits);
  const bool gz = looksGzipped(raw.data(), raw.size());
  h = parseHeader(path, gz ? inflatePrefix(path, raw.data(), raw.size(), kHeaderSize) : raw);
  if (!h.pair) {
    dataFile = path;
    data = gz ? inflateWhole(path, raw, h.voxOffset + dataBytes(h)) : std::move(raw);
    return;
  }
  dataFile = pairedImagePath(path);
  data = readPossiblyGzipped(dataFile, h.voxOffset + dataBytes(h), limits);
}

}  // namespace

VoxelData loadNifti(const std::string& path, const LoadOptions& options) {
  const std::string headerPath = headerPathFor(path);
  Header h;
  std::vector<uint8_t> data;
  std::string dataFile;
  readSources(headerPath, options.limits, h, data, dataFile);
  VoxelData v;
  v.source = path;
  v.dims = {size_t(h.dims[0]), size_t(h.dims[1]), size_t(h.dims[2])};
  v.type = h.dataType.type;
  v.space = "RAS";
  applyGeometry(headerPath, chooseAffine(headerPath, h), v);
  decodeInto(dataFile, h, data, options.limits, v);
  applyScalingRange(h, v);
  return v;
}

}  // namespace vf
