// One Jacobi step of the cross-field smoothing (thesis 5.3.2, eq. 5.14); the
// twin of smoothFieldStepReference (lib/smoothing/smooth_field.cpp). Needs no
// other file.
//
// The flies do not move while their field is smoothed, so the host builds,
// once, every fly's list of neighbours N(p_i) (within the radius, normal not
// facing away) and, per pair, the rotation of eqs. 5.12–5.13 that takes n_j to
// n_i, expressed in fixed tangent frames (e1, e2 = n × e1) of both flies: it
// maps j's frame onto i's as the 2×2 rotation (α −β; β α), where (α, β) are
// the coordinates of R e1_j in i's frame. A field direction is stored as its
// frame coordinates (u, v), so rotating a neighbour's direction into the
// fly's tangent plane costs four multiplications, and the other direction of
// its cross, n_i × d', is (−v', u').
//
// Layout (sliced ELL): flies in the grid's sorted order, in slices of eight;
// one work-item per slice, one float8 lane per fly. A slice's lists are
// padded to its longest and interleaved (entry k of lane l at
// sliceStart + 8k + l), so indices and rotations load as vload8 and the
// arithmetic is 8-wide — what PoCL turns into SIMD on a CPU. Padding points
// at a dummy fly with ρ = 0, which adds nothing.

// acos on [0, 1] by Abramowitz & Stegun 4.4.46; twin of crossfield::acosUnit.
float8 vf_sf_acos_unit8(float8 x) {
  x = clamp(x, 0.0f, 1.0f);
  const float8 p = 1.5707963050f + x * (-0.2145988016f + x * (0.0889789874f + x * (-0.0501743046f +
                   x * (0.0308918810f + x * (-0.0170881256f + x * (0.0066700901f + x * (-0.0012624911f)))))));
  return sqrt(1.0f - x) * p;
}

// field[s] = (u, v, ρ, 0): fly s's d1 in its frame and its reliability.
// Writes the new field to out (when `update`) and, per slice, for the
// smoothness figure, Σ ρ_j θ_ij (radians) and Σ ρ_j over its flies' neighbours.
__kernel void smooth_field_step(__global const uint* sliceStart, __global const uint* sliceLen,
                                __global const uint* neighbour, __global const float* alpha,
                                __global const float* beta, __global const float4* field, int update,
                                __global float4* out, __global float2* outFigure, uint slices) {
  const uint g = get_global_id(0);
  if (g >= slices) return;
  const uint base = g * 8;
  float8 u, v, rho;
#define VF_LOAD_OWN(l, c)            \
  {                                  \
    const float4 f = field[base + l]; \
    u.c = f.x;                       \
    v.c = f.y;                       \
    rho.c = f.z;                     \
  }
  VF_LOAD_OWN(0, s0) VF_LOAD_OWN(1, s1) VF_LOAD_OWN(2, s2) VF_LOAD_OWN(3, s3)
  VF_LOAD_OWN(4, s4) VF_LOAD_OWN(5, s5) VF_LOAD_OWN(6, s6) VF_LOAD_OWN(7, s7)
  const float8 zero = (float8)(0.0f);
  float8 su = zero, sv = zero, ang = zero, wt = zero;
  const uint first = sliceStart[g], len = sliceLen[g];
  for (uint k = 0; k < len; ++k) {
    const uint off = first + 8 * k;
    const uint8 j = vload8(0, neighbour + off);
    const float8 ra = vload8(0, alpha + off), rb = vload8(0, beta + off);
    float8 uj, vj, wj;
#define VF_GATHER(c)                 \
  {                                  \
    const float4 f = field[j.c];     \
    uj.c = f.x;                      \
    vj.c = f.y;                      \
    wj.c = f.z;                      \
  }
    VF_GATHER(s0) VF_GATHER(s1) VF_GATHER(s2) VF_GATHER(s3)
    VF_GATHER(s4) VF_GATHER(s5) VF_GATHER(s6) VF_GATHER(s7)
    // d'_j1 = R d_j1 in the fly's frame (eq. 5.13 via the pair's rotation).
    const float8 au = ra * uj - rb * vj, av = rb * uj + ra * vj;
    // Of ±d', ±(n_i × d') = ±(−av, au): the one closest to d_i1.
    const float8 pa = u * au + v * av, pb = v * au - u * av;
    const int8 useA = fabs(pa) >= fabs(pb);
    const float8 pd = select(pb, pa, useA);
    const float8 sw = select(-wj, wj, pd >= 0.0f);
    su += sw * select(-av, au, useA);
    sv += sw * select(au, av, useA);
    ang += wj * vf_sf_acos_unit8(fabs(pd));
    wt += wj;
  }
  // The slice's share of the figure (the host adds slices in order).
  {
    const float4 a4 = ang.lo + ang.hi, w4 = wt.lo + wt.hi;
    const float2 a2 = a4.lo + a4.hi, w2 = w4.lo + w4.hi;
    outFigure[g] = (float2)(a2.x + a2.y, w2.x + w2.y);
  }
  if (!update) return;
#define VF_STORE(l, c)                                                         \
  {                                                                \
    const float vu = rho.c * u.c + su.c, vv = rho.c * v.c + sv.c;               \
    const float l2 = vu * vu + vv * vv;                                        \
    /* Eq. 5.14 with the fly's own direction, to unit length; a fly with no */ \
    /* reliable weight keeps its own. */                                       \
    out[base + l] = l2 > 1e-24f ? (float4)(vu * rsqrt(l2), vv * rsqrt(l2), rho.c, 0.0f)   \
                                : (float4)(u.c, v.c, rho.c, 0.0f);             \
  }
  VF_STORE(0, s0) VF_STORE(1, s1) VF_STORE(2, s2) VF_STORE(3, s3)
  VF_STORE(4, s4) VF_STORE(5, s5) VF_STORE(6, s6) VF_STORE(7, s7)
#undef VF_LOAD_OWN
#undef VF_GATHER
#undef VF_STORE
}
