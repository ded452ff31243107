// The volumeflies subcommands. Each adds itself to the CLI11 app and runs
// when chosen; errors are vf::Error (exit 2 for bad input, 1 internal).
#pragma once
#include <CLI/CLI.hpp>

#include <chrono>

#include "core/session.h"
#include "scene/runner.h"

namespace vf::cli {

using Clock = std::chrono::steady_clock;

// What every command gets: the one Session main() creates for the process
// (limits, progress, devices, caches) and the top-level flags.
struct Common {
  Session& session;
  bool quiet = false;
};

// Options shared by the commands that run scenes.
struct RenderArgs {
  std::string scene, out, backend = "auto", device;
  int threads = 0;
  int64_t seed = -1;
  std::vector<std::string> set;  // scene overrides, KEY.PATH=VALUE
  bool json = false;             // render: a JSON summary on stdout instead of the file list
};
void addComputeOptions(CLI::App* c, RenderArgs& a, Session& session);
// --max-memory and --max-particles (core/limits.h), applied to the session as they are parsed.
void addLimitOptions(CLI::App* c, Session& session);
RunOptions toRunOptions(const RenderArgs& a);

void addInfo(CLI::App& app, Common& common);
void addConvert(CLI::App& app, Common& common);
void addPhantom(CLI::App& app, Common& common);
void addRender(CLI::App& app, Common& common);
void addList(CLI::App& app, Common& common);
void addStats(CLI::App& app, Common& common);
void addBench(CLI::App& app, Common& common);
void addCheckVisibility(CLI::App& app, Common& common);
void addCheckContours(CLI::App& app, Common& common);
void addLabels(CLI::App& app, Common& common);
void addTurntable(CLI::App& app, Common& common);
void addPreview(CLI::App& app, Common& common);

}  // namespace vf::cli
