// Shared helpers for the test suite: scratch folders, writing test files,
// checking BadInput messages, and locating the real scans.
#pragma once
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "styles/drawing.h"
#include "view/cone_splat.h"

namespace vf::test {

// Of a view's front-facing flies (visibility labels), the fraction seen.
inline double seenFraction(const std::vector<uint8_t>& labels) {
  size_t front = 0, seen = 0;
  for (uint8_t l : labels) {
    front += l != kNotDrawn;
    seen += l == 1;
  }
  return front ? double(seen) / double(front) : 0.0;
}

// The marks of one layer (swarm) of a drawing, in paint order.
inline std::vector<Mark> layerMarks(const Drawing& d, size_t layer) {
  std::vector<Mark> out;
  for (const auto& m : d.marks.marks)
    if (m.layer == layer) out.push_back(m);
  return out;
}

// A fresh, empty scratch folder per test, under the build tree's temp dir.
inline std::string scratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  auto dir = std::filesystem::temp_directory_path() / "vf-tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline void writeBytes(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}
// The whole file as bytes; "" when it cannot be read.
inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
inline void writeText(const std::string& path, const std::string& text) {
  writeBytes(path, text.data(), text.size());
}
inline void appendBytes(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// The bytes of `values` stored as samples of T in the given byte order, as
// a file would hold them (values are converted with static_cast).
template <typename T, typename V>
std::vector<uint8_t> encodeSamples(const std::vector<V>& values, bool bigEndian) {
  std::vector<uint8_t> out(values.size() * sizeof(T));
  const bool hostBig = [] { const uint16_t one = 1; uint8_t b; std::memcpy(&b, &one, 1); return b == 0; }();
  for (size_t i = 0; i < values.size(); ++i) {
    const T v = static_cast<T>(values[i]);
    uint8_t* p = out.data() + i * sizeof(T);
    std::memcpy(p, &v, sizeof(T));
    if (bigEndian != hostBig) std::reverse(p, p + sizeof(T));
  }
  return out;
}

// A zlib (gzip = false) or gzip stream of `in`.
inline std::vector<uint8_t> deflateBytes(const std::vector<uint8_t>& in, bool gzip, int level = 6) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, level, Z_DEFLATED, gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::vector<uint8_t> out(deflateBound(&zs, uLong(in.size())) + 32);
  zs.next_in = const_cast<Bytef*>(in.data());
  zs.avail_in = uInt(in.size());
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// Runs fn, expecting a BadInput error whose one-line message contains every
// fragment (typically the file name and the problem).
inline void expectBadInput(const std::function<void()>& fn,
                           const std::vector<std::string>& fragments) {
  try {
    fn();
    ADD_FAILURE() << "expected a BadInput error";
  } catch (const vf::Error& e) {
    EXPECT_EQ(e.kind(), vf::ErrorKind::BadInput) << e.what();
    std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "message lacks \"" << f << "\": " << msg;
  }
}

// The volumeflies binary run as a user runs it: exit code, stdout, stderr.
struct CliResult {
  int code = -1;
  std::string out, err;
};
inline CliResult runCli(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path() / "vf-cli";
  std::filesystem::create_directories(dir);
  const std::string errFile = (dir / ("stderr-" + std::to_string(::getpid()) + ".txt")).string();
  const std::string cmd = std::string(VF_BINARY) + " " + args + " 2>" + errFile;
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errFile, std::ios::binary);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

// Path of a real scan in ../shared/data, or "" (and the test is skipped with
// a message) when the folder or file is absent.
inline std::string sharedData(const std::string& name) {
  std::string path = std::string(VF_SHARED_DATA) + "/" + name;
  if (!std::filesystem::exists(path)) return "";
  return path;
}
#define VF_REQUIRE_SHARED(var, name)                                                  \
  std::string var = ::vf::test::sharedData(name);                                     \
  if (var.empty()) GTEST_SKIP() << "real scan " << name << " not found in "           \
                                << VF_SHARED_DATA << " (shared data folder absent)"

// A tiny deterministic generator for test data (no dependence on the
// standard library's distributions, which differ between implementations).
struct SplitMix {
  uint64_t s;
  double next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return double(z >> 11) * (1.0 / 9007199254740992.0);
  }
};

// Every sample of a loaded volume (a VoxelData) equals the expected value as
// a float; a mismatch names the voxel.
template <typename Volume>
void expectValues(const Volume& v, const std::vector<double>& expected) {
  ASSERT_EQ(v.values.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_FLOAT_EQ(v.values[i], static_cast<float>(expected[i])) << "voxel " << i;
}

}  // namespace vf::test
