// Shared by the libFuzzer targets (docs/robustness.md). The loaders read
// from paths, so each input is written to a file in a private folder (on
// /dev/shm when there is one, to keep per-input cost low) under the name
// the loader expects. Data files that seed headers name (data.raw,
// slice0.raw, ...) are written beside it once per process.
//
// The contract under test: a loader either returns a volume or throws
// vf::Error of kind BadInput. Anything else (another exception type, an
// Internal error, a crash, a sanitizer report, a hang, unbounded memory) is a
// finding, so it aborts for libFuzzer to record.
#pragma once
#include <unistd.h>
#include <zlib.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <typeinfo>
#include <string>
#include <vector>

#include "core/child_reader.h"
#include "core/error.h"
#include "volume/voxel_data.h"

namespace vf::fuzz {

// The loaders read .vdb and DICOM in a child process (core/child_reader.h),
// which inherits libFuzzer's crash handlers. A library crash there is
// survived by the parent and is not a finding, so the child dies by the
// default action instead; sanitizer reports on our own code in the child
// still reach libFuzzer.
inline void defaultCrashSignals() {
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, SIG_DFL);
}
inline const bool kChildHookInstalled = (vf::childReaderForkHook = defaultCrashSignals, true);

inline void writeFile(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

inline std::vector<uint8_t> deflateBytes(const std::vector<uint8_t>& in, bool gzip) {
  z_stream zs{};
  deflateInit2(&zs, 9, Z_DEFLATED, gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY);
  std::vector<uint8_t> out(deflateBound(&zs, in.size()) + 32);
  zs.next_in = const_cast<Bytef*>(in.data());
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// The private folder, made once, with the data files seeds refer to
// (fuzz/make_seeds.py writes headers naming exactly these).
inline const std::string& fuzzDir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    const std::string base = fs::is_directory("/dev/shm", ec) && access("/dev/shm", W_OK) == 0
                                 ? "/dev/shm"
                                 : fs::temp_directory_path().string();
    std::string templ = base + "/vf-fuzz-XXXXXX";
    if (!mkdtemp(templ.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::vector<uint8_t> raw(64), raw16(128), slice(16);
    for (size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<uint8_t>(i * 4);
    for (size_t i = 0; i < raw16.size(); ++i) raw16[i] = static_cast<uint8_t>(i);
    writeFile(templ + "/data.raw", raw.data(), raw.size());
    writeFile(templ + "/data16.raw", raw16.data(), raw16.size());
    const auto gz = deflateBytes(raw, true), zl = deflateBytes(raw, false);
    writeFile(templ + "/data.raw.gz", gz.data(), gz.size());
    writeFile(templ + "/data.zlib", zl.data(), zl.size());
    for (int z = 0; z < 4; ++z) {
      for (size_t i = 0; i < slice.size(); ++i) slice[i] = static_cast<uint8_t>(z * 16 + i);
      for (const char* pattern : {"/slice%d.raw", "/slice%03d.raw"}) {
        char name[64];
        std::snprintf(name, sizeof name, pattern, z);
        writeFile(templ + name, slice.data(), slice.size());
      }
    }
    static const std::string keep = templ;
    std::atexit([] { std::error_code e; std::filesystem::remove_all(keep, e); });
    return templ;
  }();
  return dir;
}

// Writes the input as fuzzDir()/name and returns its path.
inline std::string inputFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = fuzzDir() + "/" + name;
  writeFile(path, data, size);
  return path;
}

// Runs fn; BadInput is the expected way to fail, anything else aborts.
template <typename F>
void expectLoadOrBadInput(F&& fn) {
  try {
    fn();
  } catch (const vf::Error& e) {
    if (e.kind() == vf::ErrorKind::BadInput) {
      const std::string msg = e.what();
      if (msg.find('\n') == std::string::npos) return;
      std::fprintf(stderr, "BadInput message is not one line: %s\n", msg.c_str());
    } else {
      std::fprintf(stderr, "internal error on input: %s\n", e.what());
    }
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exception escaped as %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

// A loaded volume goes through the checks every volume gets.
inline void finish(VoxelData v, const std::string& path) {
  v.source = path;
  finaliseRanges(v);
}

}  // namespace vf::fuzz
