// One step of the random redistribution (thesis 4.2); the twin of
// randomStepReference (lib/redistribution/random_walk.cpp). The two random
// numbers per fly are drawn on the host (randomWalkDraw) and passed in, so
// both paths use identical numbers. Requires volume_sampling.cl before it.

__kernel void random_walk_step(__global const float4* pos, __global const float4* normal,
                               __global const float2* draws, __global const float* vol, int4 volDims,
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
  float2 d = draws[i];
  float3 p = pos[i].xyz;
  float3 q = vf_clamp_to_window(volDims, ipw, p + (t1 * cos(d.x) + t2 * sin(d.x)) * (d.y * maxStep));
  float3 g = vf_reproject(vol, volDims, ipw, &q, iso, damping, reprojections, maxStep);
  outPos[i] = (float4)(q, 0.0f);
  outNormal[i] = (float4)(vf_normal_from_gradient(g, n), 0.0f);
  outMotion[i] = length(q - p);
}
