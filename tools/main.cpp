// volumeflies: pen-and-ink illustrations of volume scans from particles.
// Exit codes: 0 success, 2 bad input or usage, 1 internal error.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "commands.h"
#include "core/error.h"

namespace {
// PoCL lists no device without a writable kernel cache.
void ensurePoclCache() {
  if (std::getenv("POCL_CACHE_DIR")) return;
  std::error_code ec;
  auto dir = std::filesystem::temp_directory_path(ec) / "volumeflies-pocl-cache";
  std::filesystem::create_directories(dir, ec);
  if (!ec) setenv("POCL_CACHE_DIR", dir.c_str(), 0);
}
}  // namespace

int main(int argc, char** argv) {
  ensurePoclCache();
  CLI::App app{"VolumeFlies: pen-and-ink illustrations (stipples, hatches, contours) of CT/MRI volumes,\n"
               "made by particles that find and cover iso-surfaces directly in the volume."};
  app.require_subcommand(1);
  app.fallthrough();  // --quiet may follow the subcommand
  vf::cli::Common common;
  app.add_flag("-q,--quiet", common.quiet, "no progress or summary lines on stderr");
  vf::cli::addInfo(app, common);
  vf::cli::addConvert(app, common);
  vf::cli::addPhantom(app, common);
  vf::cli::addRender(app, common);
  vf::cli::addList(app, common);
  vf::cli::addStats(app, common);
  vf::cli::addBench(app, common);
  vf::cli::addCheckVisibility(app, common);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const vf::Error& e) {
    std::fprintf(stderr, "volumeflies: error: %s\n", e.what());
    return e.kind() == vf::ErrorKind::BadInput ? 2 : 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "volumeflies: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "volumeflies: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
