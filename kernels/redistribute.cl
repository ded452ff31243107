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

__kernel void floaters_step(__global const float4* sortedPos, __global const uint* sortedIndex,
                            __global const uint* rowStart, __global const float4* normals, int sameSideOnly,
                            int4 gridDims, float4 gridOrigin, float cell,
                            __global const float* vol, int4 volDims, float4 ipw,
                            float sigma, float rate, float maxStep, float floorStiffness, float floorDistance,
                            float iso, float damping, int reprojections,
                            __global float4* outPos, __global float4* outNormal,
                            __global float* outEnergy, __global float* outMotion, uint count) {
  uint s = get_global_id(0);
  if (s >= count) return;
  const uint i = sortedIndex[s];
  const float3 p = sortedPos[s].xyz;
  const float3 ni = normals[i].xyz;
  const float tiny = 1e-6f * sigma;
  const float sigma2 = sigma * sigma;
  const float halfPi = M_PI_F * 0.5f;
  const float k = halfPi / sigma;
  int3 c;
  c.x = clamp((int)floor((p.x - gridOrigin.x) / cell), 0, gridDims.x - 1);
  c.y = clamp((int)floor((p.y - gridOrigin.y) / cell), 0, gridDims.y - 1);
  c.z = clamp((int)floor((p.z - gridOrigin.z) / cell), 0, gridDims.z - 1);
  const float xlo = (float)(c.x - 1), xhi = (float)(c.x + 1);
  float3 v = (float3)(0.0f);
  float energy = 0.0f, stiffness = 0.0f;
  for (int z = max(c.z - 1, 0); z <= min(c.z + 1, gridDims.z - 1); ++z)
    for (int y = max(c.y - 1, 0); y <= min(c.y + 1, gridDims.y - 1); ++y) {
      size_t row = (size_t)y + (size_t)gridDims.y * (size_t)z;
      uint b = rowStart[row], e = rowStart[row + 1];
      const uint end = e;
      while (b < e) {
        uint m = (b + e) / 2;
        if (sortedPos[m].w < xlo) b = m + 1; else e = m;
      }
      for (uint t = b; t < end; ++t) {
        const float4 q = sortedPos[t];
        if (q.w > xhi) break;
        if (t == s) continue;  // the fly itself
        float3 r = p - q.xyz;
        const float d2 = dot(r, r);
        if (d2 >= sigma2) continue;
        if (sameSideOnly && dot(ni, normals[sortedIndex[t]].xyz) < 0.0f) continue;
        float d;
        if (d2 < tiny * tiny) {
          const uint j = sortedIndex[t];
          ulong h = vf_random_bits(0, min(i, j), max(i, j));
          r = (float3)((float)(h & 0xffff) - 32767.5f, (float)((h >> 16) & 0xffff) - 32767.5f,
                       (float)((h >> 32) & 0xffff) - 32767.5f);
          r *= (i < j ? 1.0f : -1.0f) / length(r);
          d = tiny;
        } else {
          const float inv = rsqrt(d2);
          d = d2 * inv;
          r *= inv;
        }
        float a = d / sigma * halfPi;
        float cs;
        float sn = vf_sin_cos_quarter(a, &cs);
        energy += cs / sn + a - halfPi;
        v -= r * (k * (1.0f - 1.0f / (sn * sn)));
        stiffness += d < floorDistance ? floorStiffness : k * k * 2.0f * cs / (sn * sn * sn);
      }
    }
  // The fly's normal is the gradient direction from its last step.
  float3 g = dot(ni, ni) > 0.0f ? -ni : vf_gradient(vol, volDims, ipw, p);
  float gg = dot(g, g);
  float3 tangent = gg > 0.0f ? v - g * (dot(v, g) / gg) : v;
  float3 move = stiffness > 0.0f ? tangent * (rate / stiffness) : (float3)(0.0f);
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
