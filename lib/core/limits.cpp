#include "core/limits.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

#include "core/error.h"

namespace vf {

namespace {
std::string count(double n) {
  char buf[64];
  if (n >= 1e6) std::snprintf(buf, sizeof buf, "%.1fM", n / 1e6);
  else std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}
}  // namespace

uint64_t physicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return uint64_t(8) << 30;
  return uint64_t(pages) * uint64_t(size);
}

ResourceLimits ResourceLimits::resolved() const {
  ResourceLimits l;
  l.maxMemory = maxMemory ? maxMemory : physicalMemory() / 2;
  l.maxParticles = maxParticles ? maxParticles : kDefaultMaxParticles;
  return l;
}

std::string formatBytes(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[64];
  if (u == 0) std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  else std::snprintf(buf, sizeof buf, bytes < 10 ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}

uint64_t parseByteSize(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  std::string unit(end ? end : "");
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.front()))) unit.erase(0, 1);
  for (auto& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double scale = -1;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB") scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB") scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GIB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TIB") scale = 1024.0 * 1024 * 1024 * 1024;
  if (end == text.c_str() || scale < 0 || !(v > 0) || !std::isfinite(v) || v * scale >= 1.8e19)
    badInput(option + ": '" + text + "' is not a memory size (e.g. 8G, 512M, 2GiB)");
  return uint64_t(v * scale);
}

void ResourceLimits::checkMemory(const std::string& what, double bytes, const std::string& fit) const {
  const double max = double(resolved().maxMemory);
  if (bytes <= max) return;
  badInput(what + " would need " + formatBytes(bytes) + ", over the --max-memory limit of " + formatBytes(max) +
           (fit.empty() ? "" : "; " + fit) + " (or raise --max-memory)");
}

void ResourceLimits::checkParticles(const std::string& what, double n, const std::string& fit) const {
  const double max = double(resolved().maxParticles);
  if (n <= max) return;
  badInput(what + " would make about " + count(n) + " flies, over the --max-particles limit of " + count(max) +
           (fit.empty() ? "" : "; " + fit) + " (or raise --max-particles)");
}

}  // namespace vf
