// What the scene parser's files share (scene.cpp, parse_volumes.cpp,
// parse_anatomy.cpp): line numbers for messages, and the tables more than
// one of them reads.
#pragma once
#include <string>

#include <toml++/toml.h>

#include "core/params.h"
#include "scene/scene.h"

namespace vf::scene_parse {

std::string lineOf(const std::string& file, const toml::node& n);
// [x, y, z] of numbers at `key` of `t`; fails through `p` naming the key.
Vec3d vec3(const Params& p, const toml::table& t, const std::string& key);
// [light] and [swarm.light]: the same keys.
void parseLightTable(const std::string& file, const std::string& where, const toml::table* t, LightSettings& l);
// [volume] or [[volume]] (parse_volumes.cpp).
void parseVolumes(Scene& s, const toml::node* node);
// A swarm's `volume` name, [swarm.region] and [swarm.light] (parse_anatomy.cpp).
void parseSwarmAnatomy(Scene& s, SwarmSpec& spec, const toml::table& swarm, const std::string& volumeName,
                       const std::string& where, const Params& named);
// [[clip]] tables (parse_anatomy.cpp); after the swarms, whose names they check.
void parseClips(Scene& s, const toml::node* node);
// [annotations] (parse_annotations.cpp).
void parseAnnotations(Scene& s, const toml::node* node);

}  // namespace vf::scene_parse
