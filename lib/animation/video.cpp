#include "animation/video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "output/output_file.h"

extern char** environ;

namespace vf {

namespace {

bool executable(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::string findFfmpeg() {
  if (const char* env = std::getenv("VF_FFMPEG")) return executable(env) ? env : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && executable(dir + "/ffmpeg")) return dir + "/ffmpeg";
  return "";
}

void encodeMp4(const std::string& ffmpeg, const std::string& pattern, double fps, const std::string& mp4) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps);
  writeOutputFile(mp4, [&](const std::string& temp) {
    const std::string log = temp + ".log";
    // yuv420p and even sides: what every player takes; -bitexact keeps
    // ffmpeg's version string out of the file.
    std::vector<std::string> args = {ffmpeg, "-nostdin", "-hide_banner", "-loglevel", "error", "-y",
                                     "-framerate", rate, "-start_number", "1", "-i", pattern,
                                     "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-c:v", "libx264",
                                     "-pix_fmt", "yuv420p", "-threads", "1", "-fflags", "+bitexact",
                                     "-flags:v", "+bitexact", "-f", "mp4", temp};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) badInput(mp4 + ": cannot run " + ffmpeg);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const std::string why = lastLine(log);
    std::remove(log.c_str());
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      badInput(mp4 + ": ffmpeg failed" + (why.empty() ? std::string() : ": " + why));
  });
}

}  // namespace vf
