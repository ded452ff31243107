// The volumeflies subcommands. Each adds itself to the CLI11 app and runs
// when chosen; errors are vf::Error (exit 2 for bad input, 1 internal).
#pragma once
#include <CLI/CLI.hpp>

namespace vf::cli {

struct Common {
  bool quiet = false;
};

void addInfo(CLI::App& app, Common& common);
void addConvert(CLI::App& app, Common& common);
void addPhantom(CLI::App& app, Common& common);
void addRender(CLI::App& app, Common& common);
void addList(CLI::App& app, Common& common);

}  // namespace vf::cli
