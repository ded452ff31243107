// One Jacobi step of the floater redistribution (thesis 4.2.1); the twin of
// floatersStepReference (lib/redistribution/floaters.cpp). One work-item per
// fly, in cell order for locality; reads only the previous positions.
// Requires volume_sampling.cl and random.cl before it.

// sin and cos on [0, π/2] by their Taylor series to x^13 and x^12 (error
// below 6e-8 there): the pair angle never leaves that range, and PoCL's
// general sincos spends most of its time on argument reduction. Twin of
// sinCosQuarter in lib/redistribution/floaters.cpp.
float vf_sin_cos_quarter(float x, float* c) {
  float x2 = x * x;
  float s = x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f +
            x2 * (-1.0f / 39916800.0f + x2 * (1.0f / 6227020800.0f)))))));
  *c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f +
       x2 * (-1.0f / 3628800.0f + x2 * (1.0f / 479001600.0f))))));
  return s;
}

float8 vf_sin_cos_quarter8(float8 x, float8* c) {
  float8 x2 = x * x;
  float8 s = x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f +
             x2 * (-1.0f / 39916800.0f + x2 * (1.0f / 6227020800.0f)))))));
  *c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f +
       x2 * (-1.0f / 3628800.0f + x2 * (1.0f / 479001600.0f))))));
  return s;
}

float vf_sum8(float8 v) {
  float4 h = v.lo + v.hi;
  float2 q = h.lo + h.hi;
  return q.x + q.y;
}

// One work-item per fly, in sorted order. Candidates are read eight at a time
// from structure-of-arrays copies of the sorted flies (x, y, z, x cell and
// normal), padded by eight entries at the end, so the distance tests and the
// pair terms run as 8-wide vector code; that is where PoCL turns OpenCL into
// SIMD on a CPU. Coincident pairs take the scalar path of the reference.
__kernel void floaters_step(__global const float* X, __global const float* Y, __global const float* Z,
                            __global const float* CX, __global const float* NX, __global const float* NY,
                            __global const float* NZ, __global const uint* sortedIndex,
                            __global const uint* blockStart, int blocksPerRow, int blockSize, int sameSideOnly,
                            int4 gridDims, float4 gridOrigin, float cell,
                            __global const float* vol, int4 volDims, float4 ipw,
                            float sigma, float rate, float maxStep, float floorStiffness, float floorDistance,
                            float iso, float damping, int reprojections,
                            int adaptive, __global float* gain, __global float* prevEnergy,
                            float grow, float shrink, float minGain, float maxGain,
                            __global float4* outPos, __global float4* outNormal,
                            __global float* outEnergy, __global float* outMotion, uint count) {
  uint s = get_global_id(0);
  if (s >= count) return;
  const uint i = sortedIndex[s];
  const float3 p = (float3)(X[s], Y[s], Z[s]);
  const float3 ni = (float3)(NX[s], NY[s], NZ[s]);
  const float tiny = 1e-6f * sigma;
  const float tiny2 = tiny * tiny;
  const float sigma2 = sigma * sigma;
  const float halfPi = M_PI_F * 0.5f;
  const float k = halfPi / sigma;
  int3 c;
  c.x = clamp((int)floor((p.x - gridOrigin.x) / cell), 0, gridDims.x - 1);
  c.y = clamp((int)floor((p.y - gridOrigin.y) / cell), 0, gridDims.y - 1);
  c.z = clamp((int)floor((p.z - gridOrigin.z) / cell), 0, gridDims.z - 1);
  const float xlo = (float)(c.x - 1), xhi = (float)(c.x + 1);
  const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
  float8 vx = (float8)(0.0f), vy = (float8)(0.0f), vz = (float8)(0.0f), en = (float8)(0.0f), st = (float8)(0.0f);
  float3 vs = (float3)(0.0f);
  float es = 0.0f, ss = 0.0f;
  for (int z = max(c.z - 1, 0); z <= min(c.z + 1, gridDims.z - 1); ++z)
    for (int y = max(c.y - 1, 0); y <= min(c.y + 1, gridDims.y - 1); ++y) {
      const size_t first = ((size_t)y + (size_t)gridDims.y * (size_t)z) * (size_t)blocksPerRow;
      const uint end = blockStart[first + blocksPerRow];
      const uint b = blockStart[first + max(c.x - 1, 0) / blockSize];
      for (uint t = b; t < end && CX[t] <= xhi; t += 8) {
        const float8 rx = p.x - vload8(0, X + t), ry = p.y - vload8(0, Y + t), rz = p.z - vload8(0, Z + t);
        const float8 d2 = rx * rx + ry * ry + rz * rz;
        const int8 idx = (int8)((int)t) + lane;
        const float8 cx8 = vload8(0, CX + t);
        int8 ok = (idx < (int)end) & (cx8 <= xhi) & (cx8 >= xlo) & (idx != (int)s) & (d2 < sigma2);
        if (sameSideOnly)
          ok &= (ni.x * vload8(0, NX + t) + ni.y * vload8(0, NY + t) + ni.z * vload8(0, NZ + t)) >= 0.0f;
        const int8 coincident = ok & (d2 < tiny2);
        if (any(coincident)) {
          for (uint l = 0; l < 8; ++l) {
            const uint tt = t + l;
            if (tt >= end || tt == s || CX[tt] > xhi || CX[tt] < xlo) continue;
            float3 r = p - (float3)(X[tt], Y[tt], Z[tt]);
            if (dot(r, r) >= tiny2) continue;
            if (sameSideOnly && dot(ni, (float3)(NX[tt], NY[tt], NZ[tt])) < 0.0f) continue;
            const uint j = sortedIndex[tt];
            ulong h = vf_random_bits(0, min(i, j), max(i, j));
            r = (float3)((float)(h & 0xffff) - 32767.5f, (float)((h >> 16) & 0xffff) - 32767.5f,
                         (float)((h >> 32) & 0xffff) - 32767.5f);
            r *= (i < j ? 1.0f : -1.0f) / length(r);
            const float a = tiny * k;
            float cs;
            const float sn = vf_sin_cos_quarter(a, &cs);
            es += cs / sn + a - halfPi;
            vs -= r * (k * (1.0f - 1.0f / (sn * sn)));
            ss += floorStiffness;
          }
          ok &= ~coincident;
        }
        if (!any(ok)) continue;
        const float8 inv = rsqrt(fmax(d2, tiny2));
        const float8 d = d2 * inv;
        const float8 a = d * k;
        float8 cs;
        const float8 sn = vf_sin_cos_quarter8(a, &cs);
        // One division serves the three terms.
        const float8 is = 1.0f / sn, is2 = is * is, cot = cs * is;
        const float8 f = k * (1.0f - is2) * inv;  // includes r's normalisation
        const float8 zero = (float8)(0.0f);
        en += select(zero, cot + a - halfPi, ok);
        vx -= select(zero, rx * f, ok);
        vy -= select(zero, ry * f, ok);
        vz -= select(zero, rz * f, ok);
        st += select(zero, select(k * k * 2.0f * cot * is2, (float8)(floorStiffness), d < floorDistance), ok);
      }
    }
  const float3 v = vs + (float3)(vf_sum8(vx), vf_sum8(vy), vf_sum8(vz));
  const float energy = es + vf_sum8(en), stiffness = ss + vf_sum8(st);
  // The fly's normal is the gradient direction from its last step.
  float3 g = dot(ni, ni) > 0.0f ? -ni : vf_gradient(vol, volDims, ipw, p);
  float gg = dot(g, g);
  float3 tangent = gg > 0.0f ? v - g * (dot(v, g) / gg) : v;
  // The per-fly adaptive gain (FloaterAdaptive, adaptGain in floaters.h):
  // grows while the fly's energy falls, shrinks when it rises.
  float r = rate;
  if (adaptive) {
    float gnew = energy < prevEnergy[i] * (1.0f - 1e-4f) ? gain[i] * grow : gain[i] * shrink;
    gnew = clamp(gnew, minGain, maxGain);
    gain[i] = gnew;
    prevEnergy[i] = energy;
    r = gnew;
  }
  float3 move = stiffness > 0.0f ? tangent * (r / stiffness) : (float3)(0.0f);
  float len = length(move);
  if (len > maxStep) move *= maxStep / len;
  float3 qn = vf_clamp_to_window(volDims, ipw, p + move);
  float3 gq = vf_reproject(vol, volDims, ipw, &qn, iso, damping, reprojections, maxStep);
  float glen = length(g);
  float3 fallback = glen > 0.0f ? -g / glen : (float3)(0.0f, 0.0f, 1.0f);
  outPos[i] = (float4)(qn, 0.0f);
  outNormal[i] = (float4)(vf_normal_from_gradient(gq, fallback), 0.0f);
  outEnergy[i] = energy;
  outMotion[i] = length(qn - p);
}
