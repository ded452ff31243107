// libFuzzer target: the TOML scene parser, parseSceneText (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vf::fuzz::expectLoadOrBadInput(
      [&] { vf::parseSceneText(text, "fuzz.toml", vf::fuzz::fuzzDir()); });
  return 0;
}
