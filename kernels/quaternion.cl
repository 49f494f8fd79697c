// Quaternion math of the kernels, formula for formula the same as
// include/furrow/ops/quaternion.hpp (the CPU references). Quaternions are float4 (x, y, z, w),
// w the scalar part.

#include "common.cl"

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

// Shortest arc from unit `from` to unit `to`, with docs/method.md 2's deterministic half turn
// for opposite vectors.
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

// Sixteen quaternions at once, as a structure of float16s: PoCL runs atan2, sin, cos and sqrt
// on float16 as vector code, where on float4 they stay scalar (docs/performance.md 3.2). The same
// formulas as q_log and q_exp, lane by lane.
typedef struct {
  float16 x, y, z, w;
} quat16;
typedef struct {
  float16 x, y, z;
} vec16;

vec16 q16_log(quat16 q) {
  const float16 sg = select((float16)(1.0f), (float16)(-1.0f), q.w < 0.0f);
  const float16 x = sg * q.x, y = sg * q.y, z = sg * q.z, w = sg * q.w;
  const float16 s = sqrt(x * x + y * y + z * z);
  const float16 k = select(atan2(s, w) / s, (float16)(0.0f), s < 1e-12f);
  return (vec16){k * x, k * y, k * z};
}

quat16 q16_exp(vec16 u) {
  const float16 a = sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
  const int16 tiny = a < 1e-12f;
  const float16 k = select(sin(a) / a, (float16)(1.0f), tiny);
  return (quat16){k * u.x, k * u.y, k * u.z, select(cos(a), (float16)(1.0f), tiny)};
}

// Texels first .. first+15 of a float4 buffer of n texels; the missing ones read as the identity.
quat16 q16_load(__global const storage_t* p, const int first, const int n) {
  float xs[16], ys[16], zs[16], ws[16];
  for (int t = 0; t < 16; ++t) {
    const float4 v = first + t < n ? LOAD4(p, first + t) : (float4)(0.0f, 0.0f, 0.0f, 1.0f);
    xs[t] = v.x;
    ys[t] = v.y;
    zs[t] = v.z;
    ws[t] = v.w;
  }
  return (quat16){vload16(0, xs), vload16(0, ys), vload16(0, zs), vload16(0, ws)};
}

void q16_store(quat16 q, __global storage_t* p, const int first, const int n) {
  float xs[16], ys[16], zs[16], ws[16];
  vstore16(q.x, 0, xs);
  vstore16(q.y, 0, ys);
  vstore16(q.z, 0, zs);
  vstore16(q.w, 0, ws);
  for (int t = 0; t < 16 && first + t < n; ++t)
    STORE4((float4)(xs[t], ys[t], zs[t], ws[t]), p, first + t);
}

// Texels first .. first+15 of a 3-channel buffer of n logs; the missing ones read as 0 (the
// identity's log).
vec16 v16_load(__global const storage_t* p, const int first, const int n) {
  float xs[16], ys[16], zs[16];
  for (int t = 0; t < 16; ++t) {
    const float3 v = first + t < n ? LOAD3(p, first + t) : (float3)(0.0f);
    xs[t] = v.x;
    ys[t] = v.y;
    zs[t] = v.z;
  }
  return (vec16){vload16(0, xs), vload16(0, ys), vload16(0, zs)};
}
