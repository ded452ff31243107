// Every sample scene parses: a renamed parameter or visualiser must not leave
// a sample that only fails when someone runs it.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene/scene.h"

using namespace vf;

TEST(Samples, EverySampleSceneParses) {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(VF_SOURCE_DIR) + "/samples")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    EXPECT_NO_THROW(parseSceneFile(e.path().string(), ResourceLimits{})) << e.path();
  }
  EXPECT_GE(n, 10u);
}

TEST(Samples, TheDefaultSceneParses) {
  EXPECT_NO_THROW(parseSceneText(defaultSceneText(), "<default scene>", ""));
}
