// Quaternion math of the kernels, formula for formula the same as
// include/furrow/ops/quaternion.hpp (the CPU references). Quaternions are float4 (x, y, z, w),
// w the scalar part.

float4 q_conj(float4 q) { return (float4)(-q.xyz, q.w); }

float4 q_normalize(float4 q) {
  const float l = sqrt(dot(q, q));
  return l > 0.0f ? q / l : (float4)(0.0f, 0.0f, 0.0f, 1.0f);
}

// Hamilton product a (x) b.
float4 q_mul(float4 a, float4 b) {
  return (float4)(a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                  a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                  a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
                  a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
}

float3 q_rotate(float4 q, float3 v) {
  const float3 t = 2.0f * cross(q.xyz, v);
  return v + q.w * t + cross(q.xyz, t);
}

float3 v_normalize(float3 a) {
  const float l = sqrt(dot(a, a));
  return l > 0.0f ? (1.0f / l) * a : (float3)(0.0f);
}

// Shortest arc from unit `from` to unit `to`; METHOD.md's deterministic half turn for opposite
// vectors.
float4 q_shortest_arc(float3 from, float3 to) {
  const float d = 1.0f + dot(from, to);
  if (d < 1e-6f) {
    const float3 a = fabs(from);
    const float3 e = (a.x <= a.y && a.x <= a.z) ? (float3)(1.0f, 0.0f, 0.0f)
                     : (a.y <= a.z)             ? (float3)(0.0f, 1.0f, 0.0f)
                                                : (float3)(0.0f, 0.0f, 1.0f);
    return (float4)(v_normalize(cross(from, e)), 0.0f);
  }
  return q_normalize((float4)(cross(from, to), d));
}

float4 q_canonical(float4 q) { return q.w < 0.0f ? -q : q; }

float3 q_log(float4 q) {
  q = q_canonical(q);
  const float s = sqrt(dot(q.xyz, q.xyz));
  if (s < 1e-12f) return (float3)(0.0f);
  return (atan2(s, q.w) / s) * q.xyz;
}

float4 q_exp(float3 u) {
  const float a = sqrt(dot(u, u));
  if (a < 1e-12f) return (float4)(u, 1.0f);
  return (float4)((sin(a) / a) * u, cos(a));
}
