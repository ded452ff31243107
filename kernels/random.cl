// Counter-based random numbers: the OpenCL twin of lib/core/random.h, so
// kernels draw exactly the numbers the C++ reference draws.

ulong vf_mix64(ulong z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
  return z ^ (z >> 31);
}

ulong vf_random_bits(ulong seed, ulong stream, ulong counter) {
  return vf_mix64(vf_mix64(seed + 0x9e3779b97f4a7c15UL * (stream + 1)) ^ (counter * 0xd6e8feb86659fd93UL));
}

// Uniform in [0, 1) with 24 bits: exact in float on both sides.
float vf_uniform01f(ulong seed, ulong stream, ulong counter) {
  return (float)(vf_random_bits(seed, stream, counter) >> 40) * (1.0f / 16777216.0f);
}
