// Hostile input to the loaders (issue 10; docs/robustness.md): the cases an
// outside fuzzing pass found, each kept as a regression test.
//  - Allocation before validation: a small file whose header promises
//    gigabytes is refused before anything that size is allocated (checked
//    through the process's peak resident size, which a zero-filled
//    multi-gigabyte vector would raise).
//  - Checked arithmetic: dimension products and offsets that overflow.
//  - Header-referenced data files stay inside the header's folder tree
//    unless allowed, and an error about a file not read reveals nothing.
//  - Non-regular files (devices, FIFOs, directories) are refused as such.
//  - Inputs the fuzzers found (fuzz/regressions/) load or fail cleanly.
#include <sys/resource.h>
#include <sys/stat.h>
#include <zlib.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "core/limits.h"
#include "test_support.h"
#include "volume/loaders/loaders.h"

namespace fs = std::filesystem;
using vf::LoadOptions;
using vf::test::expectBadInput;
using vf::test::scratchDir;
using vf::test::writeText;

namespace {

long peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

// Runs fn (expected to throw BadInput with the fragments) and checks the
// peak resident size grew by less than 256 MB meanwhile.
void expectRefusedWithoutAllocating(const std::function<void()>& fn,
                                    const std::vector<std::string>& fragments) {
  const long before = peakRssMb();
  expectBadInput(fn, fragments);
  EXPECT_LT(peakRssMb() - before, 256) << "allocated before refusing";
}

std::string bytes(size_t n, char c = 'x') { return std::string(n, c); }

std::string mhaHeader(const std::string& dims, const std::string& dataFile,
                      const std::string& extra = "") {
  return "ObjectType = Image\nNDims = 3\nDimSize = " + dims +
         "\nElementType = MET_UCHAR\n" + extra + "ElementDataFile = " + dataFile + "\n";
}

std::string vti(const std::string& wholeExtent, const std::string& format = "appended") {
  std::string xml =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt32\">\n<ImageData WholeExtent=\"" +
      wholeExtent + "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"" + wholeExtent +
      "\"><PointData Scalars=\"v\">\n<DataArray type=\"UInt8\" Name=\"v\" format=\"" + format +
      "\"" + (format == "appended" ? " offset=\"0\"/>\n" : ">1 2 3</DataArray>\n") +
      "</PointData></Piece>\n</ImageData>\n";
  if (format == "appended")
    xml += "<AppendedData encoding=\"raw\">\n_" + std::string("\x40\0\0\0", 4) + bytes(64) +
           "\n</AppendedData>\n";
  return xml + "</VTKFile>\n";
}

std::string nhdr(const std::string& dataFile, const std::string& sizes = "4 4 4") {
  return "NRRD0004\ntype: uchar\ndimension: 3\nsizes: " + sizes +
         "\nencoding: raw\ndata file: " + dataFile + "\n";
}

}  // namespace

// ---- allocation before validation ------------------------------------------

TEST(Limits, VtiWholeExtentPromisingGigabytesIsRefusedBeforeAllocating) {
  const std::string dir = scratchDir();
  writeText(dir + "/huge.vti", vti("0 1289 0 1289 0 1289"));
  expectRefusedWithoutAllocating([&] { vf::loadVti(dir + "/huge.vti", {}); },
                                 {"huge.vti", "data truncated", "2146689000 x uint8"});
  writeText(dir + "/ascii.vti", vti("0 1289 0 1289 0 1289", "ascii"));
  expectRefusedWithoutAllocating([&] { vf::loadVti(dir + "/ascii.vti", {}); },
                                 {"ascii.vti", "data truncated", "ascii"});
}

TEST(Limits, MetaImageDimSizePromisingGigabytesIsRefusedBeforeAllocating) {
  const std::string dir = scratchDir();
  writeText(dir + "/huge.mha", mhaHeader("1290 1290 1290", "LOCAL") + bytes(64));
  expectRefusedWithoutAllocating([&] { vf::loadMetaImage(dir + "/huge.mha", {}); },
                                 {"huge.mha", "data truncated", "2146689000 bytes"});
  writeText(dir + "/data.raw", bytes(64));
  writeText(dir + "/huge.mhd", mhaHeader("1290 1290 1290", "data.raw"));
  expectRefusedWithoutAllocating([&] { vf::loadMetaImage(dir + "/huge.mhd", {}); },
                                 {"data.raw", "data truncated"});
  writeText(dir + "/text.mha",
            mhaHeader("1290 1290 1290", "LOCAL", "BinaryData = False\n") + "1 2 3\n");
  expectRefusedWithoutAllocating([&] { vf::loadMetaImage(dir + "/text.mha", {}); },
                                 {"text.mha", "data truncated", "ASCII"});
  writeText(dir + "/zip.mha",
            mhaHeader("1290 1290 1290", "LOCAL", "CompressedData = True\n") + bytes(64));
  expectRefusedWithoutAllocating([&] { vf::loadMetaImage(dir + "/zip.mha", {}); },
                                 {"zip.mha", "data truncated", "zlib-compressed"});
}

TEST(Limits, NrrdHexPromisingGigabytesIsRefusedBeforeAllocating) {
  const std::string path = scratchDir() + "/hex.nrrd";
  writeText(path, "NRRD0004\ntype: double\ndimension: 3\nsizes: 1290 1290 1290\n"
                  "endian: little\nencoding: hex\n\n00ff00ff\n");
  expectRefusedWithoutAllocating([&] { vf::loadNrrd(path, {}); },
                                 {"hex.nrrd", "data truncated", "hex data"});
}

TEST(Limits, ZlibStreamTooShortForItsSizeIsRefusedBeforeInflating) {
  std::vector<uint8_t> zero(1024, 0), packed(compressBound(1024));
  uLongf size = packed.size();
  ASSERT_EQ(compress(packed.data(), &size, zero.data(), zero.size()), Z_OK);
  // 16 GB promised from a ~20-byte stream: deflate cannot do better than 1032:1.
  expectRefusedWithoutAllocating(
      [&] { vf::inflateStream("x.gz", packed.data(), size, size_t(16) << 30, false); },
      {"x.gz", "data truncated", "zlib-compressed"});
  EXPECT_EQ(vf::inflateStream("x.gz", packed.data(), size, 1024, false), zero);
}

// ---- checked arithmetic -----------------------------------------------------

TEST(Limits, DimensionProductsThatOverflowAreRefused) {
  const std::string dir = scratchDir();
  // 2^32 cubed wraps to 0 in 64 bits: must not pass as a small volume.
  expectBadInput([&] { vf::checkDimensions("f", {1ull << 32, 1ull << 32, 1ull << 32}); },
                 {"f", "too large"});
  expectBadInput([&] { vf::checkDimensions("f", {1ull << 63, 2, 1}); }, {"f", "too large"});
  writeText(dir + "/wrap.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4294967296 "
                                "4294967296 4294967296\nencoding: raw\n\nxxxx");
  expectBadInput([&] { vf::loadNrrd(dir + "/wrap.nrrd", {}); }, {"wrap.nrrd", "too large"});
  writeText(dir + "/wrap.mha", mhaHeader("4294967296 4294967296 4294967296", "LOCAL") + "x");
  expectBadInput([&] { vf::loadMetaImage(dir + "/wrap.mha", {}); }, {"wrap.mha", "too large"});
  writeText(dir + "/wrap.desc", "file: wrap.raw\ndims: 4 4 4\ntype: uint8\n"
                                "header: 18446744073709551600\n");
  writeText(dir + "/wrap.raw", bytes(64));
  expectBadInput([&] { vf::loadDesc(dir + "/wrap.desc", {}); }, {"wrap.desc", "header", "too large"});
}

TEST(Limits, SlicePatternsWithHugeIndicesAreRefused) {
  const std::string dir = scratchDir();
  writeText(dir + "/p.mhd", mhaHeader("2 2 4", "s%d.raw 0 9223372036854775807 4611686018427387904"));
  expectBadInput([&] { vf::loadMetaImage(dir + "/p.mhd", {}); }, {"p.mhd", "pattern range"});
  // A consistent but huge pattern stops at the first missing file.
  writeText(dir + "/q.mhd", mhaHeader("1 1 1000000000", "s%d.raw 0 999999999 1"));
  expectBadInput([&] { vf::loadMetaImage(dir + "/q.mhd", {}); }, {"q.mhd", "s0.raw", "not found"});
}

// ---- header-referenced data files -----------------------------------------

TEST(Limits, DataFilesOutsideTheHeadersFolderAreRefusedWithoutRevealingThem) {
  const std::string dir = scratchDir();
  const std::string passwd = "/etc/passwd";
  ASSERT_TRUE(fs::exists(passwd));
  const std::string size = std::to_string(fs::file_size(passwd));
  const std::string dims = size + " 1 1";
  writeText(dir + "/abs.mhd", mhaHeader(dims, passwd));
  writeText(dir + "/rel.mhd", mhaHeader(dims, "../../../../../../../../../etc/passwd"));
  writeText(dir + "/abs.nhdr", nhdr(passwd, dims));
  writeText(dir + "/rel.nhdr", nhdr("../../../../../../../../../etc/passwd", dims));
  writeText(dir + "/abs.desc", "file: /etc/passwd\ndims: " + dims + "\ntype: uint8\n");
  for (const char* name : {"abs.mhd", "rel.mhd", "abs.nhdr", "rel.nhdr", "abs.desc"}) {
    SCOPED_TRACE(name);
    const std::string path = dir + "/" + name;
    try {
      vf::loadVoxelData(path);
      ADD_FAILURE() << "read a data file outside the header's folder";
    } catch (const vf::Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.kind(), vf::ErrorKind::BadInput);
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      EXPECT_NE(msg.find("outside the header's folder"), std::string::npos) << msg;
      EXPECT_NE(msg.find("--allow-outside-data"), std::string::npos) << msg;
      EXPECT_NE(msg.find("allow_outside_data"), std::string::npos) << msg;
      EXPECT_EQ(msg.find(size + " bytes"), std::string::npos) << "reveals the size: " << msg;
    }
    LoadOptions allow;
    allow.allowOutsideData = true;
    EXPECT_EQ(vf::loadVoxelData(path, allow).voxelCount(), fs::file_size(passwd));
  }
}

TEST(Limits, SymbolicLinksLeavingTheFolderAreOutsideAndSubfoldersInside) {
  const std::string dir = scratchDir();
  fs::create_directories(dir + "/series/raw");
  writeText(dir + "/series/raw/data.raw", bytes(64));
  writeText(dir + "/series/in.nhdr", nhdr("raw/data.raw"));
  EXPECT_EQ(vf::loadNrrd(dir + "/series/in.nhdr", {}).voxelCount(), 64u);
  writeText(dir + "/series/up.nhdr", nhdr("raw/../raw/data.raw"));
  EXPECT_EQ(vf::loadNrrd(dir + "/series/up.nhdr", {}).voxelCount(), 64u);
  // The sibling folder is outside series/, however it is reached.
  fs::create_directories(dir + "/other");
  writeText(dir + "/other/data.raw", bytes(64));
  writeText(dir + "/series/sib.nhdr", nhdr("../other/data.raw"));
  expectBadInput([&] { vf::loadNrrd(dir + "/series/sib.nhdr", {}); },
                 {"sib.nhdr", "line 6", "outside the header's folder"});
  fs::create_symlink(dir + "/other", dir + "/series/link");
  writeText(dir + "/series/link.nhdr", nhdr("link/data.raw"));
  expectBadInput([&] { vf::loadNrrd(dir + "/series/link.nhdr", {}); },
                 {"link.nhdr", "outside the header's folder"});
  LoadOptions allow;
  allow.allowOutsideData = true;
  EXPECT_EQ(vf::loadNrrd(dir + "/series/link.nhdr", allow).voxelCount(), 64u);
  // A slice LIST is checked name by name.
  writeText(dir + "/series/list.mhd", mhaHeader("4 4 4", "LIST") +
                                           "raw/s.raw\n../other/data.raw\nraw/s.raw\nraw/s.raw\n");
  writeText(dir + "/series/raw/s.raw", bytes(16));
  expectBadInput([&] { vf::loadMetaImage(dir + "/series/list.mhd", {}); },
                 {"list.mhd", "outside the header's folder"});
}

TEST(Limits, CliAllowOutsideDataFlag) {
  const std::string dir = scratchDir();
  fs::create_directories(dir + "/a");
  writeText(dir + "/data.raw", bytes(64));
  writeText(dir + "/a/up.nhdr", nhdr("../data.raw"));
  vf::test::CliResult r = vf::test::runCli("info --quiet " + dir + "/a/up.nhdr");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--allow-outside-data"), std::string::npos) << r.err;
  r = vf::test::runCli("info --quiet --allow-outside-data " + dir + "/a/up.nhdr");
  EXPECT_EQ(r.code, 0) << r.err;
  r = vf::test::runCli("convert --quiet --allow-outside-data " + dir + "/a/up.nhdr " + dir + "/a/up.vdb");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/a/up.vdb"));
}

// ---- non-regular files ------------------------------------------------------

TEST(Limits, DevicesFifosAndDirectoriesAreRefusedAsSuch) {
  const std::string dir = scratchDir();
  expectBadInput([&] { vf::readFileBytes("/dev/zero", vf::ResourceLimits{}); }, {"/dev/zero", "is a device"});
  ASSERT_EQ(mkfifo((dir + "/pipe.nrrd").c_str(), 0600), 0);
  expectBadInput([&] { vf::loadNrrd(dir + "/pipe.nrrd", {}); }, {"pipe.nrrd", "FIFO"});
  ASSERT_EQ(mkfifo((dir + "/pipe.raw").c_str(), 0600), 0);
  writeText(dir + "/fifo.nhdr", nhdr("pipe.raw"));
  expectBadInput([&] { vf::loadNrrd(dir + "/fifo.nhdr", {}); }, {"fifo.nhdr", "pipe.raw", "FIFO"});
  writeText(dir + "/fifo.mhd", mhaHeader("4 4 4", "pipe.raw"));
  expectBadInput([&] { vf::loadMetaImage(dir + "/fifo.mhd", {}); }, {"fifo.mhd", "pipe.raw", "FIFO"});
  writeText(dir + "/fifo.desc", "file: pipe.raw\ndims: 4 4 4\ntype: uint8\n");
  expectBadInput([&] { vf::loadDesc(dir + "/fifo.desc", {}); }, {"fifo.desc", "pipe.raw", "FIFO"});
  fs::create_directories(dir + "/sub");
  writeText(dir + "/dir.nhdr", nhdr("sub"));
  expectBadInput([&] { vf::loadNrrd(dir + "/dir.nhdr", {}); }, {"dir.nhdr", "is a directory"});
  fs::create_directories(dir + "/folder.vti");
  expectBadInput([&] { vf::loadVti(dir + "/folder.vti", {}); }, {"folder.vti", "is a directory"});
  fs::create_symlink("/dev/zero", dir + "/zero.vdb");
  expectBadInput([&] { vf::loadVdb(dir + "/zero.vdb", {}); }, {"zero.vdb", "is a device"});
}

// ---- inputs the fuzzers found -----------------------------------------------

// Every file under fuzz/regressions/TARGET/ goes through its loader: each
// must load or fail with BadInput (CI also replays them through the
// sanitizer-built fuzz targets: scripts/fuzz.sh --replay).
TEST(Limits, FuzzRegressionInputsLoadOrFailCleanly) {
  const fs::path root = fs::path(VF_SOURCE_DIR) / "fuzz" / "regressions";
  if (!fs::exists(root)) GTEST_SKIP() << "no fuzz/regressions folder";
  const std::string dir = scratchDir();
  const std::map<std::string, std::string> extension = {
      {"nrrd", ".nrrd"}, {"nhdr", ".nhdr"}, {"mha", ".mha"}, {"mhd", ".mhd"}, {"vti", ".vti"},
      {"nifti", ".nii"}, {"desc", ".desc"}, {"vdb", ".vdb"}, {"dicom", ".dcm"}};
  size_t count = 0;
  for (const auto& [target, ext] : extension) {
    if (!fs::exists(root / target)) continue;
    for (const auto& e : fs::directory_iterator(root / target)) {
      SCOPED_TRACE(e.path().string());
      const std::string copy = dir + "/" + e.path().filename().string() + ext;
      fs::copy_file(e.path(), copy, fs::copy_options::overwrite_existing);
      try {
        vf::loadVoxelData(copy);
      } catch (const vf::Error& err) {
        EXPECT_EQ(err.kind(), vf::ErrorKind::BadInput) << err.what();
        EXPECT_EQ(std::string(err.what()).find('\n'), std::string::npos) << err.what();
      }
      ++count;
    }
  }
  RecordProperty("inputs", static_cast<int>(count));
}

// ---- --max-memory in the loaders ---------------------------------------------

TEST(Limits, LoadersRefuseVolumesOverMaxMemoryBeforeAllocating) {
  const std::string dir = scratchDir();
  // 128^3 zeros gzip to a few KB: the file fits, its 8 MiB of float samples do not.
  const auto packed = vf::test::deflateBytes(std::vector<uint8_t>(128 * 128 * 128, 0), true);
  writeText(dir + "/zeros.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 128 128 128\n"
                                 "encoding: gzip\n\n" + std::string(packed.begin(), packed.end()));
  EXPECT_NO_THROW(vf::loadNrrd(dir + "/zeros.nrrd", {}));
  LoadOptions limited;
  limited.limits.maxMemory = 4 << 20;
  expectRefusedWithoutAllocating([&] { vf::loadNrrd(dir + "/zeros.nrrd", limited); },
                                 {"zeros.nrrd", "2097152 samples as floats", "8.0 MiB",
                                  "--max-memory limit of 4.0 MiB", "raise --max-memory"});
  // A file larger than the limit is refused before it is read.
  writeText(dir + "/big.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 256 128 128\n"
                               "encoding: raw\n\n" + bytes(256 * 128 * 128));
  expectBadInput([&] { vf::loadNrrd(dir + "/big.nrrd", limited); },
                 {"big.nrrd", "reading the file", "--max-memory limit of 4.0 MiB"});
}

#if defined(__SANITIZE_ADDRESS__)
#define VF_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VF_TEST_ASAN 1
#endif
#endif

// The fuzzed .vdb that made OpenVDB's reader take 1.8 GB before failing: the
// child process that reads it is capped at 64x the file's size (at least
// 512 MiB), so it now fails on the first absurd allocation.
TEST(Limits, VdbReaderChildIsCappedInMemory) {
#ifdef VF_TEST_ASAN
  GTEST_SKIP() << "the child's address-space cap is off under ASan (its shadow memory reserves terabytes)";
#else
  const fs::path input = fs::path(VF_SOURCE_DIR) / "fuzz" / "regressions" / "vdb" / "openvdb-child-slow.vdb";
  if (!fs::exists(input)) GTEST_SKIP() << "no " << input;
  const std::string copy = scratchDir() + "/slow.vdb";
  fs::copy_file(input, copy);
  expectBadInput([&] { vf::loadVoxelData(copy); },
                 {"slow.vdb", "asked for more than 512 MiB", "the file is corrupt"});
#endif
}
