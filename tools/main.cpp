// volumeflies: pen-and-ink illustrations of volume scans from particles.
// Exit codes: 0 success, 2 bad input or usage (including a resource limit
// the input would pass), 1 internal error, 130 interrupted (Ctrl-C).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/session.h"

namespace {
// PoCL lists no device without a writable kernel cache.
void ensurePoclCache() {
  if (std::getenv("POCL_CACHE_DIR")) return;
  std::error_code ec;
  auto dir = std::filesystem::temp_directory_path(ec) / "volumeflies-pocl-cache";
  std::filesystem::create_directories(dir, ec);
  if (!ec) setenv("POCL_CACHE_DIR", dir.c_str(), 0);
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// CLI11 would say "A subcommand is required" for a misspelt one; name it and
// the nearest command instead. The first word that is not an option is the
// command (the top-level options take no values).
void checkCommandName(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') continue;
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), word) != names.end()) return;
    std::string best;
    size_t bestDistance = 3;  // suggest only near misses
    for (const auto& n : names) {
      const size_t d = editDistance(word, n);
      if (d < bestDistance || (n.rfind(word, 0) == 0 && best.empty())) best = n, bestDistance = std::min(d, bestDistance);
    }
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    vf::badInput("unknown command '" + word + "'" + (best.empty() ? "" : " (did you mean " + best + "?)") +
                 "; commands: " + known);
  }
}

// CLI11's own errors in the tool's one-line form.
std::string failureMessage(const CLI::App* app, const CLI::Error& e) {
  std::string where;
  for (const CLI::App* sub = app; sub;) {
    auto chosen = sub->get_subcommands();
    if (chosen.empty()) break;
    sub = chosen.front();
    where += " " + sub->get_name();
  }
  return "volumeflies: error:" + (where.empty() ? std::string() : where + ":") + " " + e.what() +
         " (see volumeflies" + where + " --help)\n";
}
}  // namespace

int main(int argc, char** argv) {
  ensurePoclCache();
  vf::installInterruptHandler();
  CLI::App app{"VolumeFlies: pen-and-ink illustrations (stipples, hatches, contours) of CT/MRI volumes,\n"
               "made by particles that find and cover iso-surfaces directly in the volume."};
  app.require_subcommand(1);
  app.fallthrough();  // --quiet may follow the subcommand
  app.failure_message(failureMessage);
  // The one session of the process: every command runs in it, and it is
  // released before main returns, ahead of the OpenCL runtime's own teardown.
  vf::Session session;
  vf::cli::Common common{session};
  app.add_flag("-q,--quiet", common.quiet, "no progress or summary lines on stderr");
  vf::cli::addInfo(app, common);
  vf::cli::addConvert(app, common);
  vf::cli::addPhantom(app, common);
  vf::cli::addRender(app, common);
  vf::cli::addList(app, common);
  vf::cli::addStats(app, common);
  vf::cli::addBench(app, common);
  vf::cli::addCheckVisibility(app, common);
  vf::cli::addCheckContours(app, common);
  vf::cli::addLabels(app, common);
  vf::cli::addTurntable(app, common);
  vf::cli::addPreview(app, common);
  try {
    checkCommandName(app, argc, argv);
    app.parse(argc, argv);
    session.release();
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const vf::Error& e) {
    if (e.kind() == vf::ErrorKind::Interrupted) {
      std::fprintf(stderr, "volumeflies: %s; no output was left half-written\n", e.what());
      return 130;
    }
    std::fprintf(stderr, "volumeflies: error: %s\n", e.what());
    return e.kind() == vf::ErrorKind::BadInput ? 2 : 1;
  } catch (const std::bad_alloc&) {
    // The limits (--max-memory) should refuse first; this is the last resort.
    std::fprintf(stderr, "volumeflies: error: out of memory: the machine could not give an allocation the "
                         "--max-memory estimate allowed; lower --max-memory or the scene's sizes\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "volumeflies: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
