// libFuzzer target: loadVdb on a .vdb file (fuzz/fuzz_support.h).
#include <openvdb/openvdb.h>

#include "fuzz/fuzz_support.h"
#include "volume/loaders/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vf::fuzz::inputFile("in.vdb", data, size);
  vf::fuzz::expectLoadOrBadInput([&] { vf::fuzz::finish(vf::loadVdb(path, {}), path); });
  return 0;
}
