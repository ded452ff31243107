#include "core/file_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/error.h"
#include "core/limits.h"
#include "core/text.h"

namespace vf {

namespace fs = std::filesystem;

void requireRegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  switch (st.type()) {
    case fs::file_type::regular: return;
    case fs::file_type::not_found: badInput(path, "not found");
    case fs::file_type::directory: badInput(path, "is a directory, expected a file");
    case fs::file_type::block:
    case fs::file_type::character: badInput(path, "is a device, not a regular file");
    case fs::file_type::fifo: badInput(path, "is a FIFO (named pipe), not a regular file");
    case fs::file_type::socket: badInput(path, "is a socket, not a regular file");
    default: break;
  }
  badInput(path, std::string("cannot open: ") + (ec ? ec.message() : "not a regular file"));
}

std::vector<uint8_t> readFileBytes(const std::string& path, const ResourceLimits& limits) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) badInput(path, std::string("cannot open: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0) limits.checkMemory(path + ": reading the file", double(size), "");
  std::vector<uint8_t> bytes(size > 0 ? static_cast<size_t>(size) : 0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    badInput(path, "read failed");
  return bytes;
}

std::string readFileText(const std::string& path, const ResourceLimits& limits) {
  auto bytes = readFileBytes(path, limits);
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

namespace vf {

namespace {
// True when `p` lies in the tree below `dir` (both canonical).
bool inside(const fs::path& dir, const fs::path& p) {
  auto d = dir.begin(), q = p.begin();
  for (; d != dir.end(); ++d, ++q)
    if (q == p.end() || *d != *q) return false;
  return true;
}
}  // namespace

std::string resolveDataFile(const std::string& header, const std::string& where,
                            const std::string& name, bool allowOutside) {
  const std::string dir = directoryOf(header);
  const std::string resolved = resolveRelative(dir, name);
  const std::string at = where.empty() ? "" : where + ": ";
  if (!allowOutside) {
    // weakly_canonical follows symbolic links, so a link inside the folder
    // that points out of it is outside too.
    std::error_code ec1, ec2;
    const fs::path base = fs::weakly_canonical(fs::absolute(dir.empty() ? "." : dir), ec1);
    const fs::path target = fs::weakly_canonical(fs::absolute(resolved), ec2);
    if (ec1 || ec2 || !inside(base, target))
      badInput(header, at + "data file " + quoteText(name) +
                           " lies outside the header's folder; pass --allow-outside-data "
                           "(scene: [volume] allow_outside_data = true) to read it");
  }
  try {
    requireRegularFile(resolved);
  } catch (const Error& e) {
    throw Error(e.kind(), header + ": " + at + "data file " + e.what());
  }
  return resolved;
}

}  // namespace vf
