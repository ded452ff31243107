// libFuzzer target: loadDicom on one in.dcm file, a single slice or a
// multi-frame object (fuzz/fuzz_support.h). GDCM is Debian's build, not
// instrumented: the target catches crashes and hangs inside it, and ASan
// checks our code around it (header checks, frame geometry, decoding into
// the volume), not GDCM's own reads.
#include "fuzz/fuzz_support.h"
#include "volume/loaders/dicom.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vf::fuzz::inputFile("in.dcm", data, size);
  vf::fuzz::expectLoadOrBadInput([&] { vf::fuzz::finish(vf::loadDicom(path, {}), path); });
  return 0;
}
