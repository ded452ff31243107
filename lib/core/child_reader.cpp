#include "core/child_reader.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/limits.h"

#if defined(__SANITIZE_ADDRESS__)
#define VF_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VF_ASAN 1
#endif
#endif

namespace vf {

void (*childReaderForkHook)() = nullptr;

namespace {

// RLIMIT_AS counts the mappings inherited from the parent (thread stacks,
// the OpenCL runtime), so the cap is what the child maps now plus the budget.
void capAddressSpace(uint64_t budget) {
#ifndef VF_ASAN
  long pages = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  const long page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return;
  const rlim_t cap = rlim_t(uint64_t(pages) * uint64_t(page) + budget);
  const rlimit limit{cap, cap};
  ::setrlimit(RLIMIT_AS, &limit);
#else
  (void)budget;
#endif
}

void writeAll(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return;
    p += k;
    n -= static_cast<size_t>(k);
  }
}

// Status byte the child sends before its payload.
constexpr char kOk = 'K', kBadInput = 'B', kInternal = 'I', kInterrupted = 'C', kNoMemory = 'M';

[[noreturn]] void runChild(int out, uint64_t budget, const std::function<std::string()>& read) {
  if (childReaderForkHook) childReaderForkHook();
  // Ctrl-C ends the reader at once; the parent, whose handler only sets a
  // flag, then reports the interrupt (exit 130) rather than a bad file.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  capAddressSpace(budget);
  const int devnull = ::open("/dev/null", O_WRONLY);
  if (devnull >= 0) ::dup2(devnull, 2);
  char status = kOk;
  std::string payload;
  try {
    payload = read();
  } catch (const Error& e) {
    status = e.kind() == ErrorKind::BadInput ? kBadInput : e.kind() == ErrorKind::Interrupted ? kInterrupted : kInternal;
    payload = e.what();
  } catch (const std::bad_alloc&) {
    status = kNoMemory;
  } catch (const std::exception& e) {
    status = kInternal;
    payload = e.what();
  } catch (...) {
    status = kInternal;
    payload = "unknown exception";
  }
  writeAll(out, &status, 1);
  writeAll(out, payload.data(), payload.size());
  ::close(out);
  ::_exit(0);  // no atexit handlers or static destructors of the parent's state
}

}  // namespace

uint64_t childReadBudget(uint64_t inputBytes, uint64_t factor, uint64_t floor, const ResourceLimits& limits) {
  const uint64_t scaled = inputBytes > UINT64_MAX / factor ? UINT64_MAX : inputBytes * factor;
  return std::min<uint64_t>(std::max(floor, scaled), limits.resolved().maxMemory);
}

ChildDeadline ChildDeadline::forInput(uint64_t inputBytes) {
  ChildDeadline d;
  d.totalSeconds = 120.0 + double(inputBytes) / double(uint64_t(4) << 20);
  return d;
}

namespace {

// User plus system CPU ticks of a process and whether it waits on the disk
// (state D, which is progress too); ticks -1 when /proc cannot tell.
struct ProcessTime {
  long long ticks = -1;
  bool inIo = false;
};

ProcessTime processTime(pid_t pid) {
  char name[64];
  std::snprintf(name, sizeof name, "/proc/%d/stat", int(pid));
  ProcessTime t;
  FILE* f = std::fopen(name, "r");
  if (!f) return t;
  char buf[1024];
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = '\0';
  // The command name in parentheses may hold spaces; the fields follow the last ')'.
  const char* p = std::strrchr(buf, ')');
  char state = 0;
  unsigned long long utime = 0, stime = 0;
  if (p && std::sscanf(p + 1, " %c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &state, &utime,
                       &stime) == 3) {
    t.ticks = (long long)(utime + stime);
    t.inIo = state == 'D';
  }
  return t;
}

struct ChildEnd {
  std::string reply;
  int wstatus = 0;
  std::string stopped;  // why the parent killed it; empty when it ended by itself
};

ChildEnd runChildOnce(uint64_t budget, const std::function<std::string()>& read, const ChildDeadline& deadline) {
  int fds[2];
  if (::pipe(fds) != 0) internalError(std::string("pipe: ") + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) internalError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    runChild(fds[1], budget, read);
  }
  ::close(fds[1]);
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  const Clock::time_point start = Clock::now();
  Clock::time_point lastProgress = start;
  long long lastTicks = -1;
  // Often enough to see a stall within a quarter of its limit.
  const int waitMs = int(std::clamp(deadline.stallSeconds * 250.0, 10.0, 1000.0));
  ChildEnd end;
  // Read straight into the reply's spare capacity: a separate buffer would
  // be allocated and zeroed per call, which under ASan (a fresh mapping per
  // large block) cost more than the child's whole read of a small file.
  std::string& reply = end.reply;
  size_t used = 0;
  while (true) {
    pollfd ready{fds[0], POLLIN, 0};
    const int r = ::poll(&ready, 1, waitMs);
    // A signal meant for this process alone (a SIGTERM to the tool) does not
    // reach the child; it is ended here so the interrupt is not held up.
    if (signalled()) {
      ::kill(pid, SIGKILL);
      end.stopped = "interrupted";
      break;
    }
    if (r < 0 && errno == EINTR) continue;
    const Clock::time_point now = Clock::now();
    if (r > 0) {
      if (reply.size() - used < (size_t(1) << 16)) reply.resize(std::max<size_t>(2 * reply.size(), size_t(1) << 16));
      const ssize_t k = ::read(fds[0], reply.data() + used, reply.size() - used);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) break;
      used += static_cast<size_t>(k);
      lastProgress = now;
      continue;
    }
    const ProcessTime t = processTime(pid);
    // Without /proc only the whole time limit can tell a stuck child.
    if (t.ticks < 0 || t.ticks != lastTicks || t.inIo) lastProgress = now;
    lastTicks = t.ticks;
    char why[96] = "";
    if (seconds(now - lastProgress) >= deadline.stallSeconds)
      std::snprintf(why, sizeof why, "no progress for %.3g s", deadline.stallSeconds);
    else if (seconds(now - start) >= deadline.totalSeconds)
      std::snprintf(why, sizeof why, "not done after %.3g s", deadline.totalSeconds);
    if (why[0]) {
      ::kill(pid, SIGKILL);
      end.stopped = why;
      break;
    }
  }
  reply.resize(used);
  ::close(fds[0]);
  while (::waitpid(pid, &end.wstatus, 0) < 0 && errno == EINTR) {}
  return end;
}

}  // namespace

std::string readInChild(const std::string& path, const std::string& reader, uint64_t budget,
                        const std::function<std::string()>& read, const ChildDeadline& deadline) {
  ChildEnd end = runChildOnce(budget, read, deadline);
  if (!end.stopped.empty() && !signalled()) end = runChildOnce(budget, read, deadline);
  if (signalled()) throwIfSignalled(("reading " + path).c_str());
  if (!end.stopped.empty())
    badInput(path, reader + " stopped twice (" + end.stopped + "); the file is corrupt or the reader is stuck");
  const int wstatus = end.wstatus;
  std::string& reply = end.reply;
  if (WIFSIGNALED(wstatus) && (WTERMSIG(wstatus) == SIGINT || WTERMSIG(wstatus) == SIGTERM))
    throwIfSignalled(("reading " + path).c_str());
  if (WIFSIGNALED(wstatus) || !WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0 || reply.empty())
    badInput(path, reader + " failed on it (" +
                       std::string(WIFSIGNALED(wstatus) ? strsignal(WTERMSIG(wstatus))
                                                        : "exit " + std::to_string(WEXITSTATUS(wstatus))) +
                       "); the file is corrupt");
  const char status = reply[0];
  reply.erase(0, 1);  // in place: a volume's samples can be gigabytes
  const std::string& payload = reply;
  switch (status) {
    case kOk: return reply;
    case kBadInput: throw Error(ErrorKind::BadInput, payload);
    case kInterrupted: throw Error(ErrorKind::Interrupted, payload);
    case kNoMemory:
      badInput(path, reader + " asked for more than " + formatBytes(double(budget)) +
                         "; the file is corrupt (or raise --max-memory)");
    default: internalError(path + ": " + reader + ": " + payload);
  }
}

}  // namespace vf
