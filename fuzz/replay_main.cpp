// A main() for the fuzz targets without libFuzzer, so that CI replays the
// seeds and fuzz/regressions/ in the GCC sanitizer build (build-asan) it has
// already made, instead of a second whole build with clang (docs/robustness.md).
// It takes the arguments scripts/fuzz.sh --replay gives libFuzzer: files and
// folders (walked in name order) of inputs, each run once through
// LLVMFuzzerTestOneInput; -timeout=N (seconds per input, default 10) is
// kept, other -flags are libFuzzer's and ignored. A crash, an abort from the
// target's contract or a sanitizer report ends the run non-zero, as under
// libFuzzer; the input being run is printed first so the log names it.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<std::string> inputsOf(const std::string& arg) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  if (!fs::is_directory(arg, ec)) return {arg};
  for (fs::recursive_directory_iterator it(arg, ec), end; it != end && !ec; it.increment(ec))
    if (it->is_regular_file(ec)) files.push_back(it->path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned timeout = 10;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("-timeout=", 0) == 0) {
      timeout = unsigned(std::strtoul(arg.c_str() + 9, nullptr, 10));
    } else if (arg.empty() || arg[0] != '-') {
      const std::vector<std::string> found = inputsOf(arg);
      inputs.insert(inputs.end(), found.begin(), found.end());
    }
  }
  // An input over the limit is a finding, as libFuzzer's -timeout makes it:
  // the default action of SIGALRM ends the run non-zero.
  std::signal(SIGALRM, SIG_DFL);
  for (const std::string& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
      return 1;
    }
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "Running: %s\n", path.c_str());
    static const uint8_t kNone = 0;  // libFuzzer passes no null pointer, even for an empty input
    ::alarm(timeout);
    LLVMFuzzerTestOneInput(bytes.empty() ? &kNone : bytes.data(), bytes.size());
    ::alarm(0);
  }
  std::fprintf(stderr, "Executed %zu inputs\n", inputs.size());
  return 0;
}
