// Resource limits every input-sized allocation is checked against before it
// happens: memory (--max-memory, default half the machine's RAM) and flies
// (--max-particles). A run's limits live in its Session (core/session.h);
// stages far from the command line (loaders, ID buffers, pictures) get them
// as a value in their options. Over a limit is bad input (exit 2) naming what
// would be allocated, how much it needs and what would fit.
#pragma once
#include <cstdint>
#include <string>

namespace vf {

// Physical memory from sysconf, or 8 GiB when it cannot be read.
uint64_t physicalMemory();
constexpr uint64_t kDefaultMaxParticles = 50'000'000;

struct ResourceLimits {
  uint64_t maxMemory = 0;     // bytes; 0 = the default (half the RAM)
  uint64_t maxParticles = 0;  // flies per swarm; 0 = the default

  // These limits with 0 fields replaced by their defaults.
  ResourceLimits resolved() const;

  // BadInput "<what> would need <bytes>, over the --max-memory limit of <max>;
  // <fit>" when bytes exceeds the limit. `fit` says which setting would fit.
  void checkMemory(const std::string& what, double bytes, const std::string& fit) const;
  // The same for a number of flies against --max-particles.
  void checkParticles(const std::string& what, double count, const std::string& fit) const;
};

// What one fly costs through a typical render (location, redistribution,
// visibility, SVG and PNG): measured 1.0 KiB per fly above the baseline for
// 577k flies of the sphere phantom (step 0.002, filter on, Dots).
constexpr double kBytesPerFly = 1024.0;

// "1.5 GiB", "340 MiB", "12 KiB", "80 bytes".
std::string formatBytes(double bytes);
// Parses "8G", "512M", "2GiB", "1.5 GB", "100000" (bytes); units are powers
// of 1024. BadInput naming `option` when it is not a size.
uint64_t parseByteSize(const std::string& text, const std::string& option);

}  // namespace vf
