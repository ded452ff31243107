// Resource limits every input-sized allocation is checked against before it
// happens: memory (--max-memory, default half the machine's RAM) and flies
// (--max-particles). They are process-wide because they bound the run, not
// one plugin, and the allocation sites (behaviours, ID buffers, pictures) lie
// far from the command line. Over a limit is bad input (exit 2) naming what
// would be allocated, how much it needs and what would fit.
#pragma once
#include <cstdint>
#include <string>

namespace vf {

struct ResourceLimits {
  uint64_t maxMemory = 0;     // bytes; 0 = the default (half the RAM)
  uint64_t maxParticles = 0;  // flies per swarm; 0 = the default
};

// Physical memory from sysconf, or 8 GiB when it cannot be read.
uint64_t physicalMemory();
constexpr uint64_t kDefaultMaxParticles = 50'000'000;
// What one fly costs through a typical render (location, redistribution,
// visibility, SVG and PNG): measured 1.0 KiB per fly above the baseline for
// 577k flies of the sphere phantom (step 0.002, filter on, Dots).
constexpr double kBytesPerFly = 1024.0;

// Sets the limits (0 fields take their defaults) and returns the effective ones.
const ResourceLimits& setResourceLimits(const ResourceLimits& limits);
const ResourceLimits& resourceLimits();

// "1.5 GiB", "340 MiB", "12 KiB", "80 bytes".
std::string formatBytes(double bytes);
// Parses "8G", "512M", "2GiB", "1.5 GB", "100000" (bytes); units are powers
// of 1024. BadInput naming `option` when it is not a size.
uint64_t parseByteSize(const std::string& text, const std::string& option);

// BadInput "<what> would need <bytes>, over the --max-memory limit of <max>;
// <fit>" when bytes exceeds the limit. `fit` says which setting would fit.
void checkMemory(const std::string& what, double bytes, const std::string& fit);
// The same for a number of flies against --max-particles.
void checkParticles(const std::string& what, double count, const std::string& fit);

}  // namespace vf
