// Runs a scene given as TOML text through the library, for tests that need
// the flies, the volume and the views.
#pragma once
#include <string>

#include "core/progress.h"
#include "scene/runner.h"

namespace vf::test {

struct RanScene {
  Scene scene;
  Volume volume;
};

inline RanScene runSceneText(const std::string& text, int threads = 2, Backend backend = Backend::Reference,
                             const std::string& name = "test.toml") {
  Scene s = parseSceneText(text, name, "");
  Progress quiet(true);
  Volume v = loadSceneVolume(s, quiet);
  RunOptions opt;
  opt.threads = threads;
  opt.backend = backend;
  runScripts(s, v, opt, quiet);
  return {std::move(s), std::move(v)};
}

}  // namespace vf::test
