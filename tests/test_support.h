// Shared helpers for the test suite: scratch folders, writing test files,
// checking BadInput messages, and locating the real scans.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "drawing/drawing.h"

namespace vf::test {

// A fresh, empty scratch folder per test, under the build tree's temp dir.
// The marks of one layer (swarm) of a drawing, in paint order.
inline std::vector<Mark> layerMarks(const Drawing& d, size_t layer) {
  std::vector<Mark> out;
  for (const auto& m : d.marks.marks)
    if (m.layer == layer) out.push_back(m);
  return out;
}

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
inline void writeText(const std::string& path, const std::string& text) {
  writeBytes(path, text.data(), text.size());
}
inline void appendBytes(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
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

}  // namespace vf::test
