// libFuzzer target: loadNrrd on a in.nhdr file (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "volume/loaders/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vf::fuzz::inputFile("in.nhdr", data, size);
  vf::fuzz::expectLoadOrBadInput([&] { vf::fuzz::finish(vf::loadNrrd(path, {}), path); });
  return 0;
}
