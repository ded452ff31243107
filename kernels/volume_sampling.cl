// Trilinear sampling of the dense normalised volume, clamped to the grid, and
// its central-difference gradient: the OpenCL twin of Volume::valueIndex and
// Volume::gradient (lib/volume/volume.cpp). Prepended to kernels that sample.

inline __attribute__((always_inline)) float vf_value_index(__global const float* vol, int4 dims, float x, float y, float z) {
  x = clamp(x, 0.0f, (float)(dims.x - 1));
  y = clamp(y, 0.0f, (float)(dims.y - 1));
  z = clamp(z, 0.0f, (float)(dims.z - 1));
  int i = min((int)x, max(dims.x - 2, 0));
  int j = min((int)y, max(dims.y - 2, 0));
  int k = min((int)z, max(dims.z - 2, 0));
  float fx = x - (float)i, fy = y - (float)j, fz = z - (float)k;
  size_t sx = dims.x > 1 ? 1 : 0;
  size_t sy = dims.y > 1 ? (size_t)dims.x : 0;
  size_t sz = dims.z > 1 ? (size_t)dims.x * (size_t)dims.y : 0;
  __global const float* p = vol + (size_t)i + (size_t)dims.x * ((size_t)j + (size_t)dims.y * (size_t)k);
  float c00 = p[0] + fx * (p[sx] - p[0]);
  float c10 = p[sy] + fx * (p[sy + sx] - p[sy]);
  float c01 = p[sz] + fx * (p[sz + sx] - p[sz]);
  float c11 = p[sz + sy] + fx * (p[sz + sy + sx] - p[sz + sy]);
  float c0 = c00 + fy * (c10 - c00);
  float c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

// w: window position; ipw: index units per window unit, per axis.
inline __attribute__((always_inline)) float vf_value(__global const float* vol, int4 dims, float4 ipw, float3 w) {
  return vf_value_index(vol, dims, w.x * ipw.x, w.y * ipw.y, w.z * ipw.z);
}

inline __attribute__((always_inline)) float3 vf_gradient(__global const float* vol, int4 dims, float4 ipw, float3 w) {
  float x = w.x * ipw.x, y = w.y * ipw.y, z = w.z * ipw.z;
  float3 g;
  g.x = (vf_value_index(vol, dims, x + 1.0f, y, z) - vf_value_index(vol, dims, x - 1.0f, y, z)) * 0.5f * ipw.x;
  g.y = (vf_value_index(vol, dims, x, y + 1.0f, z) - vf_value_index(vol, dims, x, y - 1.0f, z)) * 0.5f * ipw.y;
  g.z = (vf_value_index(vol, dims, x, y, z + 1.0f) - vf_value_index(vol, dims, x, y, z - 1.0f)) * 0.5f * ipw.z;
  return g;
}

// Twin of clampToWindow (surface.h): the window box is (dims - 1) / ipw.
inline __attribute__((always_inline)) float3 vf_clamp_to_window(int4 dims, float4 ipw, float3 p) {
  float3 ext = (float3)((float)(dims.x - 1) / ipw.x, (float)(dims.y - 1) / ipw.y, (float)(dims.z - 1) / ipw.z);
  return clamp(p, (float3)(0.0f), ext);
}

// Damped reprojection onto F = 0 (thesis eq. 4.6); twin of reproject() in
// lib/redistribution/surface.h. Returns the gradient of the last iteration.
inline __attribute__((always_inline)) float3 vf_reproject(__global const float* vol, int4 dims, float4 ipw, float3* p, float iso, float damping,
                    int iterations, float maxMove) {
  float3 g = (float3)(0.0f);
  for (int k = 0; k < iterations; ++k) {
    g = vf_gradient(vol, dims, ipw, *p);
    float gg = dot(g, g);
    if (gg <= 0.0f) break;
    float f = vf_value(vol, dims, ipw, *p) - iso;
    float3 d = g * (damping * f / gg);
    float len = length(d);
    if (len > maxMove) d *= maxMove / len;
    *p = vf_clamp_to_window(dims, ipw, *p - d);
  }
  return g;
}

float3 vf_normal_from_gradient(float3 g, float3 fallback) {
  float len = length(g);
  return len > 0.0f ? -g / len : fallback;
}
