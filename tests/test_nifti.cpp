// NIfTI-1 loader tests. Each test writes its own small file with a minimal
// header builder, so the expected geometry and values are known exactly.
#include <cmath>
#include <cstring>

#include <zlib.h>

#include "test_support.h"
#include "volume/loaders/loaders.h"

namespace vf {
namespace {

using test::expectBadInput;
using test::scratchDir;
using test::writeBytes;

// Just the header fields the loader reads; defaults give a valid uint8 file.
struct NiftiSpec {
  int16_t dim[8] = {3, 2, 3, 4, 1, 1, 1, 1};
  int16_t datatype = 2, bitpix = 8;
  float pixdim[8] = {1, 1, 1, 1, 0, 0, 0, 0};
  float voxOffset = 352, slope = 0, inter = 0;
  int16_t qformCode = 0, sformCode = 0;
  float quatern[3] = {0, 0, 0}, qoffset[3] = {0, 0, 0};
  float srow[3][4] = {};
  const char* magic = "n+1";
  bool bigEndian = false;
};

// A spec of the given datatype and bit width with scl_slope/scl_inter.
NiftiSpec scaled(int16_t datatype, int16_t bitpix, float slope, float inter = 0) {
  NiftiSpec s;
  s.datatype = datatype;
  s.bitpix = bitpix;
  s.slope = slope;
  s.inter = inter;
  return s;
}

bool hostIsBig() { return hostEndian() == Endian::Big; }

template <typename T>
void put(std::vector<uint8_t>& b, size_t at, T v, bool big) {
  uint8_t buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));
  if (big != hostIsBig()) std::reverse(buf, buf + sizeof(T));
  std::memcpy(b.data() + at, buf, sizeof(T));
}

std::vector<uint8_t> header(const NiftiSpec& s) {
  std::vector<uint8_t> b(352, 0);
  const bool be = s.bigEndian;
  put<int32_t>(b, 0, 348, be);
  for (int i = 0; i < 8; ++i) put<int16_t>(b, 40 + 2 * i, s.dim[i], be);
  put<int16_t>(b, 70, s.datatype, be);
  put<int16_t>(b, 72, s.bitpix, be);
  for (int i = 0; i < 8; ++i) put<float>(b, 76 + 4 * i, s.pixdim[i], be);
  put<float>(b, 108, s.voxOffset, be);
  put<float>(b, 112, s.slope, be);
  put<float>(b, 116, s.inter, be);
  put<int16_t>(b, 252, s.qformCode, be);
  put<int16_t>(b, 254, s.sformCode, be);
  for (int i = 0; i < 3; ++i) {
    put<float>(b, 256 + 4 * i, s.quatern[i], be);
    put<float>(b, 268 + 4 * i, s.qoffset[i], be);
    for (int c = 0; c < 4; ++c) put<float>(b, 280 + 16 * i + 4 * c, s.srow[i][c], be);
  }
  std::memcpy(b.data() + 344, s.magic, std::strlen(s.magic) + 1);
  return b;
}

template <typename T>
std::vector<uint8_t> encode(const std::vector<double>& values, bool big) {
  return test::encodeSamples<T>(values, big);
}

std::vector<uint8_t> concat(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<uint8_t> gzip(const std::vector<uint8_t>& in) { return test::deflateBytes(in, true); }

// 24 values (2 x 3 x 4) spanning a signed range.
std::vector<double> ramp(double start = -5) {
  std::vector<double> v(24);
  for (size_t i = 0; i < v.size(); ++i) v[i] = start + double(i);
  return v;
}

std::string writeNii(const std::string& dir, const std::string& name, const NiftiSpec& s,
                     const std::vector<uint8_t>& data) {
  std::string path = dir + "/" + name;
  auto bytes = concat(header(s), data);
  writeBytes(path, bytes.data(), bytes.size());
  return path;
}

// A file `name` with the header `s` and 24 uint8 samples fails to load,
// with the fragments in the message.
void expectUint8Refused(const std::string& name, const NiftiSpec& s, const std::vector<std::string>& fragments) {
  const std::string path = writeNii(scratchDir(), name, s, encode<uint8_t>(ramp(0), false));
  expectBadInput([&] { loadNifti(path, {}); }, fragments);
}

void expectVec(const openvdb::math::Vec3d& got, const openvdb::math::Vec3d& want) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-5) << "component " << i;
}
void expectColumn(const VoxelData& v, int c, const openvdb::math::Vec3d& want) {
  expectVec(openvdb::math::Vec3d(v.direction[0][c], v.direction[1][c], v.direction[2][c]), want);
}

struct TypeCase {
  int16_t code, bits;
  ScalarType type;
  std::vector<uint8_t> (*encode)(const std::vector<double>&, bool);
  double start;  // first ramp value; unsigned types start at 0
};

const TypeCase kTypes[] = {
    {2, 8, ScalarType::UInt8, encode<uint8_t>, 0},
    {256, 8, ScalarType::Int8, encode<int8_t>, -5},
    {4, 16, ScalarType::Int16, encode<int16_t>, -5},
    {512, 16, ScalarType::UInt16, encode<uint16_t>, 0},
    {8, 32, ScalarType::Int32, encode<int32_t>, -5},
    {768, 32, ScalarType::UInt32, encode<uint32_t>, 0},
    {1024, 64, ScalarType::Int64, encode<int64_t>, -5},
    {1280, 64, ScalarType::UInt64, encode<uint64_t>, 0},
    {16, 32, ScalarType::Float32, encode<float>, -5.5},
    {64, 64, ScalarType::Float64, encode<double>, -5.5},
};

TEST(Nifti, RoundTripsEveryDatatypeInBothByteOrders) {
  auto dir = scratchDir();
  for (bool big : {false, true}) {
    for (const auto& t : kTypes) {
      SCOPED_TRACE(std::string(scalarName(t.type)) + (big ? " big" : " little"));
      NiftiSpec s;
      s.datatype = t.code;
      s.bitpix = t.bits;
      s.bigEndian = big;
      auto values = ramp(t.start);
      auto path = writeNii(dir, "t.nii", s, t.encode(values, big));
      VoxelData v = loadNifti(path, {});
      EXPECT_EQ(v.type, t.type);
      EXPECT_EQ(v.dims, (std::array<size_t, 3>{2, 3, 4}));
      ASSERT_EQ(v.values.size(), values.size());
      for (size_t i = 0; i < values.size(); ++i) EXPECT_FLOAT_EQ(v.values[i], float(values[i]));
      EXPECT_EQ(v.formatRange[0], 0.0);  // unscaled: left for finaliseRanges
      EXPECT_EQ(v.formatRange[1], 0.0);
    }
  }
}

TEST(Nifti, AppliesSclSlopeAndInterAndMapsFormatRange) {
  auto values = ramp();
  VoxelData v = loadNifti(writeNii(scratchDir(), "s.nii", scaled(4, 16, 2, -10), encode<int16_t>(values, false)), {});
  for (size_t i = 0; i < values.size(); ++i)
    EXPECT_FLOAT_EQ(v.values[i], float(values[i] * 2 - 10));
  EXPECT_DOUBLE_EQ(v.formatRange[0], -32768.0 * 2 - 10);
  EXPECT_DOUBLE_EQ(v.formatRange[1], 32767.0 * 2 - 10);
}

TEST(Nifti, NegativeSlopeGivesSortedFormatRange) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.slope = -0.5;
  s.inter = 100;
  VoxelData v = loadNifti(writeNii(dir, "n.nii", s, encode<uint8_t>(ramp(0), false)), {});
  EXPECT_FLOAT_EQ(v.values[4], 98.0f);
  EXPECT_DOUBLE_EQ(v.formatRange[0], 255 * -0.5 + 100);
  EXPECT_DOUBLE_EQ(v.formatRange[1], 100.0);
}

TEST(Nifti, ZeroOrIdentityScalingLeavesValuesAlone) {
  auto dir = scratchDir();
  for (float slope : {0.0f, 1.0f}) {
    NiftiSpec s;
    s.slope = slope;
    VoxelData v = loadNifti(writeNii(dir, "z.nii", s, encode<uint8_t>(ramp(0), false)), {});
    EXPECT_FLOAT_EQ(v.values[7], 7.0f);
    EXPECT_EQ(v.formatRange[1], 0.0);
  }
}

TEST(Nifti, FloatDataWithSlopeLeavesRangeToData) {
  VoxelData v = loadNifti(writeNii(scratchDir(), "f.nii", scaled(16, 32, 3), encode<float>(ramp(), false)), {});
  EXPECT_FLOAT_EQ(v.values[0], -15.0f);
  finaliseRanges(v);
  EXPECT_DOUBLE_EQ(v.formatRange[0], -15.0);
  EXPECT_DOUBLE_EQ(v.formatRange[1], 54.0);
}

TEST(Nifti, PixdimOnlyGivesAbsoluteSpacingAndZeroOrigin) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.pixdim[1] = 0.5f;
  s.pixdim[2] = -2.0f;
  s.pixdim[3] = 3.0f;
  s.qoffset[0] = 99;  // ignored: qform_code is 0
  VoxelData v = loadNifti(writeNii(dir, "p.nii", s, encode<uint8_t>(ramp(0), false)), {});
  expectVec(v.spacing, {0.5, 2.0, 3.0});
  expectVec(v.origin, {0, 0, 0});
  for (int c = 0; c < 3; ++c)
    expectColumn(v, c, openvdb::math::Vec3d(c == 0, c == 1, c == 2));
}

TEST(Nifti, QformGivesRotationSpacingOriginAndQfac) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.qformCode = 1;
  // 90° about z: a = d = sqrt(1/2).
  s.quatern[2] = float(std::sqrt(0.5));
  s.pixdim[0] = -1;  // qfac flips the third index axis
  s.pixdim[1] = 2;
  s.pixdim[2] = 3;
  s.pixdim[3] = 4;
  s.qoffset[0] = 10;
  s.qoffset[1] = 20;
  s.qoffset[2] = -30;
  VoxelData v = loadNifti(writeNii(dir, "q.nii", s, encode<uint8_t>(ramp(0), false)), {});
  expectVec(v.spacing, {2, 3, 4});
  expectVec(v.origin, {10, 20, -30});
  expectColumn(v, 0, {0, 1, 0});
  expectColumn(v, 1, {-1, 0, 0});
  expectColumn(v, 2, {0, 0, -1});
}

TEST(Nifti, QformWithHalfTurnQuaternion) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.qformCode = 2;
  s.quatern[0] = 1;  // b = 1: 180° about x, a = 0
  VoxelData v = loadNifti(writeNii(dir, "h.nii", s, encode<uint8_t>(ramp(0), false)), {});
  expectColumn(v, 0, {1, 0, 0});
  expectColumn(v, 1, {0, -1, 0});
  expectColumn(v, 2, {0, 0, -1});
}

TEST(Nifti, SformIsPreferredOverQform) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.qformCode = 1;
  s.quatern[2] = float(std::sqrt(0.5));
  s.qoffset[0] = 1000;
  s.sformCode = 2;
  const float srow[3][4] = {{0, 0, 3, 5}, {-2, 0, 0, 6}, {0, 1.5f, 0, 7}};
  std::memcpy(s.srow, srow, sizeof srow);
  s.pixdim[1] = s.pixdim[2] = s.pixdim[3] = 9;  // the sform's own scale wins
  VoxelData v = loadNifti(writeNii(dir, "sf.nii", s, encode<uint8_t>(ramp(0), false)), {});
  expectVec(v.spacing, {2, 1.5, 3});
  expectVec(v.origin, {5, 6, 7});
  expectColumn(v, 0, {0, -1, 0});
  expectColumn(v, 1, {0, 0, 1});
  expectColumn(v, 2, {1, 0, 0});
}

TEST(Nifti, BigEndianHeaderWithScalingAndSform) {
  auto dir = scratchDir();
  NiftiSpec s = scaled(512, 16, 0.25f);
  s.bigEndian = true;
  s.sformCode = 1;
  const float srow[3][4] = {{1.5f, 0, 0, -1}, {0, 1.5f, 0, -2}, {0, 0, 2.5f, -3}};
  std::memcpy(s.srow, srow, sizeof srow);
  auto values = ramp(1000);
  VoxelData v = loadNifti(writeNii(dir, "be.nii", s, encode<uint16_t>(values, true)), {});
  for (size_t i = 0; i < values.size(); ++i) EXPECT_FLOAT_EQ(v.values[i], float(values[i] / 4));
  expectVec(v.spacing, {1.5, 1.5, 2.5});
  expectVec(v.origin, {-1, -2, -3});
  EXPECT_DOUBLE_EQ(v.formatRange[1], 65535 / 4.0);
}

TEST(Nifti, ReadsGzippedNii) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.datatype = 4;
  s.bitpix = 16;
  s.pixdim[3] = 2.5f;
  auto values = ramp();
  auto gz = gzip(concat(header(s), encode<int16_t>(values, false)));
  std::string path = dir + "/g.nii.gz";
  writeBytes(path, gz.data(), gz.size());
  VoxelData v = loadNifti(path, {});
  ASSERT_EQ(v.values.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) EXPECT_FLOAT_EQ(v.values[i], float(values[i]));
  EXPECT_DOUBLE_EQ(v.spacing[2], 2.5);
}

TEST(Nifti, AcceptsExtensionsBeforeVoxOffset) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.voxOffset = 368;
  std::vector<uint8_t> ext(16, 0xAB);  // extension bytes are skipped
  auto path = writeNii(dir, "x.nii", s, concat(ext, encode<uint8_t>(ramp(0), false)));
  EXPECT_FLOAT_EQ(loadNifti(path, {}).values[3], 3.0f);
}

TEST(Nifti, AcceptsFourDimensionalWithOneVolume) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.dim[0] = 4;
  s.dim[4] = 1;
  EXPECT_EQ(loadNifti(writeNii(dir, "4d.nii", s, encode<uint8_t>(ramp(0), false)), {}).values.size(),
            24u);
}

TEST(Nifti, ReadsHdrImgPair) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.magic = "ni1";
  s.voxOffset = 0;
  s.datatype = 16;
  s.bitpix = 32;
  auto hdr = header(s);
  hdr.resize(348);
  writeBytes(dir + "/pair.hdr", hdr.data(), hdr.size());
  auto img = encode<float>(ramp(), false);
  writeBytes(dir + "/pair.img", img.data(), img.size());
  EXPECT_FLOAT_EQ(loadNifti(dir + "/pair.hdr", {}).values[23], 18.0f);
  EXPECT_FLOAT_EQ(loadNifti(dir + "/pair.img", {}).values[0], -5.0f);
}

TEST(Nifti, MissingImgOfPairIsBadInput) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.magic = "ni1";
  s.voxOffset = 0;
  auto hdr = header(s);
  writeBytes(dir + "/lonely.hdr", hdr.data(), hdr.size());
  expectBadInput([&] { loadNifti(dir + "/lonely.hdr", {}); },
                 {"lonely.hdr", "lonely.img", "not found"});
}

// ---- malformed files -------------------------------------------------------

TEST(Nifti, TruncatedHeaderIsBadInput) {
  auto dir = scratchDir();
  auto h = header(NiftiSpec{});
  writeBytes(dir + "/short.nii", h.data(), 200);
  expectBadInput([&] { loadNifti(dir + "/short.nii", {}); },
                 {"short.nii", "truncated header", "348", "200"});
}

TEST(Nifti, TruncatedDataStatesExpectedAndFoundBytes) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.datatype = 4;
  s.bitpix = 16;
  auto data = encode<int16_t>(ramp(), false);
  data.resize(40);
  auto path = writeNii(dir, "cut.nii", s, data);
  expectBadInput([&] { loadNifti(path, {}); },
                 {"cut.nii", "truncated data", "expected 48", "found 40"});
}

TEST(Nifti, TrailingBytesAreBadInput) {
  auto dir = scratchDir();
  auto data = encode<uint8_t>(ramp(0), false);
  data.resize(30);
  auto path = writeNii(dir, "long.nii", NiftiSpec{}, data);
  expectBadInput([&] { loadNifti(path, {}); }, {"long.nii", "longer", "expected 24", "found 30"});
}

TEST(Nifti, WrongMagicIsBadInput) {
  NiftiSpec s;
  s.magic = "abc";
  expectUint8Refused("m.nii", s, {"m.nii", "wrong magic", "abc", "byte 344"});
}

TEST(Nifti, WrongSizeofHdrIsBadInput) {
  auto dir = scratchDir();
  std::vector<uint8_t> junk(400, 7);
  writeBytes(dir + "/j.nii", junk.data(), junk.size());
  expectBadInput([&] { loadNifti(dir + "/j.nii", {}); }, {"j.nii", "not a NIfTI-1 file", "sizeof_hdr"});
}

TEST(Nifti, Nifti2IsRefusedByName) {
  auto dir = scratchDir();
  std::vector<uint8_t> b(600, 0);
  put<int32_t>(b, 0, 540, false);
  writeBytes(dir + "/two.nii", b.data(), b.size());
  expectBadInput([&] { loadNifti(dir + "/two.nii", {}); }, {"two.nii", "NIfTI-2"});
}

TEST(Nifti, UnsupportedDatatypesAreNamed) {
  auto dir = scratchDir();
  for (auto [code, name] : {std::pair<int16_t, const char*>{32, "complex64"}, {128, "RGB24"},
                            {1792, "complex128"}, {77, "not a NIfTI-1 datatype"}}) {
    NiftiSpec s;
    s.datatype = code;
    s.bitpix = 0;
    auto path = writeNii(dir, "dt.nii", s, std::vector<uint8_t>(200));
    expectBadInput([&] { loadNifti(path, {}); },
                   {"dt.nii", "datatype code " + std::to_string(code), name});
  }
}

TEST(Nifti, BitpixDisagreeingWithDatatypeIsBadInput) {
  NiftiSpec s;
  s.bitpix = 16;
  expectUint8Refused("bp.nii", s, {"bp.nii", "bitpix", "16", "uint8"});
}

TEST(Nifti, AbsurdDimensionsAreRefusedBeforeAllocating) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.dim[1] = s.dim[2] = s.dim[3] = 32000;
  auto path = writeNii(dir, "big.nii", s, std::vector<uint8_t>(16));
  expectBadInput([&] { loadNifti(path, {}); }, {"big.nii", "too large", "GiB"});
}

TEST(Nifti, BadDimensionFieldsAreBadInput) {
  NiftiSpec rank5;
  rank5.dim[0] = 5;
  expectUint8Refused("r5.nii", rank5, {"r5.nii", "dim[0]", "5"});
  NiftiSpec series;
  series.dim[0] = 4;
  series.dim[4] = 2;
  expectUint8Refused("t2.nii", series, {"t2.nii", "dim[4] = 2"});
  NiftiSpec negative;
  negative.dim[2] = -3;
  expectUint8Refused("neg.nii", negative, {"neg.nii", "dim[2]", "-3"});
}

TEST(Nifti, BadGeometryIsBadInput) {
  NiftiSpec zero;
  zero.pixdim[2] = 0;
  expectUint8Refused("z.nii", zero, {"z.nii", "pixdim[2]", "positive"});
  NiftiSpec flat;
  flat.sformCode = 1;
  const float srow[3][4] = {{1, 1, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 0}};
  std::memcpy(flat.srow, srow, sizeof srow);
  expectUint8Refused("flat.nii", flat, {"flat.nii", "sform", "degenerate"});
}

TEST(Nifti, BadVoxOffsetIsBadInput) {
  NiftiSpec s;
  s.voxOffset = 100;
  expectUint8Refused("vo.nii", s, {"vo.nii", "vox_offset", "100"});
}

TEST(Nifti, CorruptGzipIsBadInput) {
  auto dir = scratchDir();
  auto gz = gzip(concat(header(NiftiSpec{}), encode<uint8_t>(ramp(0), false)));
  for (size_t i = 12; i < gz.size() - 8; ++i) gz[i] ^= 0x5A;
  writeBytes(dir + "/bad.nii.gz", gz.data(), gz.size());
  expectBadInput([&] { loadNifti(dir + "/bad.nii.gz", {}); }, {"bad.nii.gz", "corrupt"});
}

TEST(Nifti, TruncatedGzipIsBadInput) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.dim[1] = s.dim[2] = s.dim[3] = 40;  // enough data that the cut lands in voxels
  std::vector<uint8_t> data(40 * 40 * 40);
  for (size_t i = 0; i < data.size(); ++i) data[i] = uint8_t(i * 7919 % 251);
  auto gz = gzip(concat(header(s), data));
  gz.resize(gz.size() / 2);
  writeBytes(dir + "/cut.nii.gz", gz.data(), gz.size());
  expectBadInput([&] { loadNifti(dir + "/cut.nii.gz", {}); }, {"cut.nii.gz", "truncated"});
}

TEST(Nifti, GzipWithLyingHeaderIsRefusedBeforeInflating) {
  auto dir = scratchDir();
  NiftiSpec s;
  s.dim[1] = s.dim[2] = s.dim[3] = 1000;  // 1 GB promised, 24 bytes present
  auto gz = gzip(concat(header(s), encode<uint8_t>(ramp(0), false)));
  writeBytes(dir + "/lie.nii.gz", gz.data(), gz.size());
  expectBadInput([&] { loadNifti(dir + "/lie.nii.gz", {}); },
                 {"lie.nii.gz", "needs 1000000352 bytes", "gzip trailer records 376"});
}

TEST(Nifti, MissingFileIsBadInput) {
  auto dir = scratchDir();
  expectBadInput([&] { loadNifti(dir + "/none.nii", {}); }, {"none.nii", "not found"});
}

}  // namespace
}  // namespace vf
