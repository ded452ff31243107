// One step of the random redistribution (thesis 4.2); the twin of
// randomStepReference (lib/redistribution/random_walk.cpp), drawing the same
// two numbers per fly as randomWalkDraw. Requires volume_sampling.cl and
// random.cl before it.

__kernel void random_walk_step(__global const float4* pos, __global const float4* normal,
                               ulong seed, ulong stream, __global const float* vol, int4 volDims,
                               float4 ipw, float maxStep, float iso, float damping, int reprojections,
                               __global float4* outPos, __global float4* outNormal,
                               __global float* outMotion, uint count) {
  uint i = get_global_id(0);
  if (i >= count) return;
  float3 n = normal[i].xyz;
  if (dot(n, n) == 0.0f) n = (float3)(0.0f, 0.0f, 1.0f);
  float3 a = fabs(n.x) < 0.9f ? (float3)(1.0f, 0.0f, 0.0f) : (float3)(0.0f, 1.0f, 0.0f);
  float3 t1 = normalize(cross(n, a));
  float3 t2 = cross(n, t1);
  float2 d = (float2)(2.0f * M_PI_F * vf_uniform01f(seed, stream, 2 * (ulong)i),
                      vf_uniform01f(seed, stream, 2 * (ulong)i + 1));
  float3 p = pos[i].xyz;
  float3 q = vf_clamp_to_window(volDims, ipw, p + (t1 * cos(d.x) + t2 * sin(d.x)) * (d.y * maxStep));
  float3 g = vf_reproject(vol, volDims, ipw, &q, iso, damping, reprojections, maxStep);
  outPos[i] = (float4)(q, 0.0f);
  outNormal[i] = (float4)(vf_normal_from_gradient(g, n), 0.0f);
  outMotion[i] = length(q - p);
}
