// Counter-based random numbers: every value is a pure function of
// (seed, stream, counter), so results never depend on thread count or the
// order particles are processed in. Streams name a purpose (a behaviour, a
// step); counters are usually particle indices.
#pragma once
#include <cstdint>

namespace vf {

inline uint64_t mix64(uint64_t z) {
  // splitmix64's finaliser: a bijection with good avalanche.
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline uint64_t randomBits(uint64_t seed, uint64_t stream, uint64_t counter) {
  return mix64(mix64(seed + 0x9e3779b97f4a7c15ULL * (stream + 1)) ^ (counter * 0xd6e8feb86659fd93ULL));
}

// Uniform in [0, 1) with 53 bits.
inline double uniform01(uint64_t seed, uint64_t stream, uint64_t counter) {
  return double(randomBits(seed, stream, counter) >> 11) * (1.0 / 9007199254740992.0);
}

// Uniform in [0, 1) with 24 bits: exact in float, so OpenCL kernels
// (kernels/random.cl) draw bit-identical numbers.
inline float uniform01f(uint64_t seed, uint64_t stream, uint64_t counter) {
  return float(randomBits(seed, stream, counter) >> 40) * (1.0f / 16777216.0f);
}

// Stable stream ids from names, so adding a behaviour never shifts another's numbers.
constexpr uint64_t streamId(const char* name, uint64_t salt = 0) {
  uint64_t h = 1469598103934665603ULL ^ salt;
  for (const char* p = name; *p; ++p) h = (h ^ uint64_t(static_cast<unsigned char>(*p))) * 1099511628211ULL;
  return h;
}

}  // namespace vf
