// Trilinear sampling of the dense normalised volume, clamped to the grid, and
// its central-difference gradient: the OpenCL twin of Volume::valueIndex and
// Volume::gradient (lib/volume/volume.cpp). Prepended to kernels that sample.
//
// Built with -DVF_CUBIC=1 (a scan's interpolation = "cubic"), vf_value,
// vf_gradient and vf_reproject sample the Catmull–Rom tricubic instead: the
// float twin of CubicField::valueGradient (lib/surface/curvature.cpp), which
// Volume::surfaceSample uses on the reference path.

#ifndef VF_CUBIC
#define VF_CUBIC 0
#endif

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

// Catmull–Rom weights for the value (w) and the first derivative (d) on the
// taps floor(x) - 1 .. floor(x) + 2, clamped to 0 .. n - 1 (edge values
// outside the grid): catmullRomValueTaps in lib/surface/curvature.cpp.
inline __attribute__((always_inline)) void vf_catmull_rom_taps(float x, int n, float* w, float* d, int* idx) {
  x = clamp(x, -4.0f, (float)n + 3.0f);
  const float f = floor(x), t = x - f;
  const float t2 = t * t, t3 = t2 * t;
  w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
  w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
  w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
  w[3] = 0.5f * (t3 - t2);
  d[0] = 0.5f * (-3.0f * t2 + 4.0f * t - 1.0f);
  d[1] = 0.5f * (9.0f * t2 - 10.0f * t);
  d[2] = 0.5f * (-9.0f * t2 + 8.0f * t + 1.0f);
  d[3] = 0.5f * (3.0f * t2 - 2.0f * t);
  const int base = (int)f - 1;
  for (int a = 0; a < 4; ++a) idx[a] = clamp(base + a, 0, n - 1);
}

// The Catmull–Rom tricubic at window position w: its value, and its
// gradient in window units into *g. 64 taps, summed as CubicField does.
inline __attribute__((always_inline)) float vf_cubic_value_gradient(__global const float* vol, int4 dims, float4 ipw,
                                                                    float3 w, float3* g) {
  float wx[4], dx[4], wy[4], dy[4], wz[4], dz[4];
  int ix[4], iy[4], iz[4];
  vf_catmull_rom_taps(w.x * ipw.x, dims.x, wx, dx, ix);
  vf_catmull_rom_taps(w.y * ipw.y, dims.y, wy, dy, iy);
  vf_catmull_rom_taps(w.z * ipw.z, dims.z, wz, dz, iz);
  const size_t sy = (size_t)dims.x, sz = (size_t)dims.x * (size_t)dims.y;
  float val = 0.0f, gx = 0.0f, gy = 0.0f, gz = 0.0f;
  for (int c = 0; c < 4; ++c) {
    float a0 = 0.0f, a1 = 0.0f, b0 = 0.0f;
    for (int b = 0; b < 4; ++b) {
      __global const float* row = vol + (size_t)iy[b] * sy + (size_t)iz[c] * sz;
      const float v0 = row[ix[0]], v1 = row[ix[1]], v2 = row[ix[2]], v3 = row[ix[3]];
      const float s0 = wx[0] * v0 + wx[1] * v1 + wx[2] * v2 + wx[3] * v3;
      const float s1 = dx[0] * v0 + dx[1] * v1 + dx[2] * v2 + dx[3] * v3;
      a0 += wy[b] * s0;
      a1 += wy[b] * s1;
      b0 += dy[b] * s0;
    }
    val += wz[c] * a0;
    gx += wz[c] * a1;
    gy += wz[c] * b0;
    gz += dz[c] * a0;
  }
  *g = (float3)(gx * ipw.x, gy * ipw.y, gz * ipw.z);
  return val;
}

#if VF_CUBIC
inline __attribute__((always_inline)) float vf_value(__global const float* vol, int4 dims, float4 ipw, float3 w) {
  float3 g;
  return vf_cubic_value_gradient(vol, dims, ipw, w, &g);
}

inline __attribute__((always_inline)) float3 vf_gradient(__global const float* vol, int4 dims, float4 ipw, float3 w) {
  float3 g;
  vf_cubic_value_gradient(vol, dims, ipw, w, &g);
  return g;
}
#else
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
#endif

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
#if VF_CUBIC
    float f = vf_cubic_value_gradient(vol, dims, ipw, *p, &g) - iso;
    float gg = dot(g, g);
    if (gg <= 0.0f) break;
#else
    g = vf_gradient(vol, dims, ipw, *p);
    float gg = dot(g, g);
    if (gg <= 0.0f) break;
    float f = vf_value(vol, dims, ipw, *p) - iso;
#endif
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
