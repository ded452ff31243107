// libFuzzer target: loadNifti on a in.nii file (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "volume/loaders/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vf::fuzz::inputFile("in.nii", data, size);
  vf::fuzz::expectLoadOrBadInput([&] { vf::fuzz::finish(vf::loadNifti(path, {}), path); });
  return 0;
}
