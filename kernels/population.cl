// Population control's per-fly work (lib/population/population.h): the
// density survey and the remove/split decision, twins of surveyReference and
// decideReference. One work-item per fly in cell order; the neighbour
// structure is the shared CellGrid (cells of 2h). Requires random.cl.

// Runs the body (the variadic part: it may hold commas) for every fly t
// (sorted slot) in the 27 cells around p.
#define VF_FOR_EACH_NEAR(p, ...)                                                                    \
  {                                                                                                 \
    int3 c;                                                                                         \
    c.x = clamp((int)floor((p.x - gridOrigin.x) / cell), 0, gridDims.x - 1);                        \
    c.y = clamp((int)floor((p.y - gridOrigin.y) / cell), 0, gridDims.y - 1);                        \
    c.z = clamp((int)floor((p.z - gridOrigin.z) / cell), 0, gridDims.z - 1);                        \
    const float xlo = (float)(c.x - 1), xhi = (float)(c.x + 1);                                     \
    for (int z = max(c.z - 1, 0); z <= min(c.z + 1, gridDims.z - 1); ++z)                           \
      for (int y = max(c.y - 1, 0); y <= min(c.y + 1, gridDims.y - 1); ++y) {                       \
        const size_t first = ((size_t)y + (size_t)gridDims.y * (size_t)z) * (size_t)blocksPerRow;   \
        const uint end = blockStart[first + blocksPerRow];                                          \
        for (uint t = blockStart[first + max(c.x - 1, 0) / blockSize]; t < end && sorted[t].w <= xhi; ++t) { \
          if (sorted[t].w < xlo) continue;                                                          \
          __VA_ARGS__                                                                               \
        }                                                                                           \
      }                                                                                             \
  }

__kernel void population_survey(__global const float4* sorted, __global const uint* sortedIndex,
                                __global const uint* blockStart, int blocksPerRow, int blockSize, int4 gridDims,
                                float4 gridOrigin, float cell, __global const float4* normal, float h,
                                __global float* outDensity, __global float4* outPush, uint count) {
  const uint s = get_global_id(0);
  if (s >= count) return;
  const uint i = sortedIndex[s];
  const float3 p = sorted[s].xyz;
  const float reach2 = 4.0f * h * h, tiny = 1e-6f * h;
  float rho = 0.0f;
  float3 push = (float3)(0.0f);
  VF_FOR_EACH_NEAR(p, {
    if (t == s) continue;
    const float3 r = p - sorted[t].xyz;
    const float d2 = dot(r, r);
    if (d2 >= reach2) continue;
    const float x = 1.0f - 0.25f * d2 / (h * h), w = x * x;
    rho += w;
    if (d2 > tiny * tiny) push += r * (w * rsqrt(d2));
  })
  const float3 n = normal[i].xyz;
  const float nn = dot(n, n);
  if (nn > 0.0f) push -= n * (dot(push, n) / nn);
  outDensity[i] = rho;
  outPush[i] = (float4)(push, 0.0f);
}

// (density, key) order: true when a comes first.
int vf_before(float da, ulong ka, float db, ulong kb) { return da < db || (da == db && ka < kb); }

__kernel void population_decide(__global const float4* sorted, __global const uint* sortedIndex,
                                __global const uint* blockStart, int blocksPerRow, int blockSize, int4 gridDims,
                                float4 gridOrigin, float cell, __global const float* density, float h,
                                float removeAt, float addAt, ulong seed, ulong stream, ulong round,
                                __global uchar* outDecision, uint count) {
  const uint s = get_global_id(0);
  if (s >= count) return;
  const uint i = sortedIndex[s];
  const float3 p = sorted[s].xyz;
  const float di = density[i];
  const ulong ki = vf_random_bits(seed, stream, (round << 32) | (ulong)i);
  const float close2 = 0.25f * h * h, removeReach2 = h * h, splitReach2 = 2.25f * h * h;
  int hasClose = 0, mostCrowded = 1, mostCrowdedClose = 1, sparsest = 1;
  VF_FOR_EACH_NEAR(p, {
    if (t == s) continue;
    const float3 r = p - sorted[t].xyz;
    const float d2 = dot(r, r);
    if (d2 >= splitReach2) continue;
    const uint j = sortedIndex[t];
    const ulong kj = vf_random_bits(seed, stream, (round << 32) | (ulong)j);
    const int first = vf_before(density[j], kj, di, ki);
    if (d2 < close2) { hasClose = 1; mostCrowdedClose &= first; }
    if (d2 < removeReach2) mostCrowded &= first;
    sparsest &= !first;
  })
  uchar decision = 0;
  if ((hasClose && mostCrowdedClose) || (di > removeAt && mostCrowded)) decision = 1;
  else if (di < addAt && !hasClose && sparsest) decision = 2;
  outDecision[i] = decision;
}
