// Runs a scene given as TOML text through the library, for tests that need
// the flies, the volume and the views.
#pragma once
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/session.h"
#include "scene/runner.h"

namespace vf::test {

// The session the scene ran in comes with it: later stages (visibility,
// drawing, writing) run in the same one. Declared first, it goes last.
struct RanScene {
  std::unique_ptr<Session> session;
  Scene scene;
  SceneVolumes volumes;
  const Volume& volume() const { return volumes.frame(); }
};

inline RanScene runSceneText(const std::string& text, int threads = 2, Backend backend = Backend::Reference,
                             const std::string& name = "test.toml", const ResourceLimits& limits = {}) {
  auto session = std::make_unique<Session>(limits);
  Scene s = parseSceneText(text, name, "");
  SceneVolumes v = loadSceneVolumes(*session, s, threads);
  RunOptions opt;
  opt.threads = threads;
  opt.backend = backend;
  runScripts(*session, s, v, opt);
  return {std::move(session), std::move(s), std::move(v)};
}

// One swarm of headSceneText(): an iso-surface of the phantom head,
// located at the scene's step.
struct HeadSwarm {
  std::string name, iso;
  std::string colour;      // "" = the default ink
  std::string filter;      // "true", "false", or "" for the default
  int floaters = 0;        // DistributeFloaters steps (reference path) after locating
  std::string visualiser;  // the lines of its [swarm.visualiser]
};

// The small phantom head the scene tests draw: the camera at azimuth 30,
// elevation 10, a 60 mm square page. By default the skin (iso 40) filters
// and the bone (iso 200) does not, both drawn as Dots.
struct HeadScene {
  int size = 64;
  std::string step = "0.012";
  std::string files = R"(["head.svg", "head.png"])";
  int dpi = 150;
  // Lines right after `dpi`, so more [output] keys or whole tables: line 13
  // of the text is the first of them.
  std::string extra;
  std::vector<HeadSwarm> swarms{{"skin", "40", "", "true", 8, "type = \"Dots\"\n"},
                                {"bone", "200", "#a02020", "false", 0, "type = \"Dots\"\n"}};
};

inline std::string headSceneText(const HeadScene& h) {
  std::string text = "seed = 3\n[volume]\nphantom = \"head\"\nsize = " + std::to_string(h.size) +
                     "\n[camera]\nazimuth = 30\nelevation = 10\n[output]\nfiles = " + h.files +
                     "\nwidth_mm = 60\nheight_mm = 60\ndpi = " + std::to_string(h.dpi) + "\n" + h.extra + "\n";
  for (const HeadSwarm& s : h.swarms) {
    text += "[[swarm]]\nname = \"" + s.name + "\"\n";
    if (!s.colour.empty()) text += "colour = \"" + s.colour + "\"\n";
    if (!s.filter.empty()) text += "filter = " + s.filter + "\n";
    text += "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + s.iso + "\nstep = " + h.step + "\n";
    if (s.floaters > 0)
      text += "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = " + std::to_string(s.floaters) +
              "\nbackend = \"reference\"\n";
    text += "[swarm.visualiser]\n" + s.visualiser;
  }
  return text;
}

// `s` with the first `from` replaced by `to`; a missing `from` fails the test.
inline std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace vf::test
