#include "output/output_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/interrupt.h"

namespace vf {

namespace fs = std::filesystem;

std::string outputTarget(const std::string& path) {
  fs::path p(path);
  std::error_code ec;
  // 40 hops, as the kernel allows, so a loop of links ends in an error.
  for (int hops = 0; fs::is_symlink(p, ec); ++hops) {
    if (hops == 40) badInput(path, "too many levels of symbolic links");
    fs::path to = fs::read_symlink(p, ec);
    if (ec) badInput(path, "cannot read symbolic link: " + ec.message());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p.lexically_normal().string();
}

namespace {
bool sameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}
}  // namespace

void refuseOverwritingInputs(const std::string& output, const std::vector<std::string>& inputs) {
  for (const auto& in : inputs)
    if (!in.empty() && sameFile(output, in))
      badInput(output, "is the input " + in + ": an output never replaces an input; choose another output name");
}

void writeOutputFile(const std::string& path, const std::function<void(const std::string&)>& write) {
  writeAtomically(outputTarget(path), [&](const std::string& temp) {
    throwIfSignalled("writing");
    write(temp);
    throwIfSignalled("writing");
  });
}

void writeOutputBytes(const std::string& path, const std::string& bytes) {
  writeOutputFile(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) badInput(path, std::string("cannot write output: ") + std::strerror(errno));
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) badInput(path, "cannot write output: the disk may be full");
  });
}

}  // namespace vf
