// The scene file as a TOML table, overrides applied: what parseSceneText
// reads, and what the preview (tools/cmd_preview.cpp) shows as current
// values and saves as the tuned scene.
#pragma once
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scene/scene.h"

namespace vf {

// Parses `text` (errors name `name` and the line) and applies the
// "KEY.PATH=VALUE" overrides as --set does.
toml::table sceneTable(const std::string& text, const std::string& name, const std::vector<std::string>& overrides);
// A scene from its table; messages name `name`.
Scene parseSceneTable(const toml::table& root, const std::string& name, const std::string& dir);

}  // namespace vf
