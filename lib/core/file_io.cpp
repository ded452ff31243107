#include "core/file_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/error.h"

namespace vf {

namespace fs = std::filesystem;

std::vector<uint8_t> readFileBytes(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) badInput(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) badInput(path, std::string("cannot open: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(size > 0 ? static_cast<size_t>(size) : 0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    badInput(path, "read failed");
  return bytes;
}

std::string readFileText(const std::string& path) {
  auto bytes = readFileBytes(path);
  return std::string(bytes.begin(), bytes.end());
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  std::string temp = path + ".tmp-" + std::to_string(::getpid());
  try {
    write(temp);
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    badInput(path, "cannot write output: " + ec.message());
  }
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  writeAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) badInput(path, std::string("cannot create output: ") + std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) badInput(path, "write failed");
  });
}

std::string directoryOf(const std::string& path) {
  return fs::path(path).parent_path().string();
}

std::string resolveRelative(const std::string& baseDir, const std::string& path) {
  fs::path p(path);
  if (p.is_absolute() || baseDir.empty()) return p.lexically_normal().string();
  return (fs::path(baseDir) / p).lexically_normal().string();
}

}  // namespace vf
