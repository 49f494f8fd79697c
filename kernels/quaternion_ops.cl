// The elementwise quaternion operations (ops/quaternion_ops.hpp). Every kernel takes its input
// tile buffers, the output, the texel count n, then its parameters; work-item i handles texels
// i*TPI .. i*TPI+TPI-1. Maps are float4 unless said; "planes" buffers hold K tiles back to back.
#include "common.cl"
#include "quaternion.cl"

#define FOR_TEXELS(i)                          \
  const int first_ = (int)get_global_id(0) * TPI; \
  for (int i = first_; i < first_ + TPI && i < n; ++i)

__kernel void build_detail(__global const storage_t* n_s, __global const storage_t* n_prev,
                           __global storage_t* out, const int n, const float threshold) {
  FOR_TEXELS(i) {
    const float4 a = LOAD4(n_s, i), b = LOAD4(n_prev, i);
    float4 q = (float4)(0.0f, 0.0f, 0.0f, 1.0f);
    if (a.w >= threshold && b.w > 0.0f) q = q_shortest_arc(a.xyz, b.xyz);
    STORE4(q, out, i);
  }
}

__kernel void cancel_object(__global const storage_t* q_i, __global const storage_t* q_0,
                            __global storage_t* out, const int n) {
  FOR_TEXELS(i) { STORE4(q_mul(LOAD4(q_i, i), q_conj(LOAD4(q_0, i))), out, i); }
}

// r = rot(n_0 -> n_i) carries the neutral's detail onto the expression's turned surface first.
__kernel void cancel_frame(__global const storage_t* q_i, __global const storage_t* q_0,
                           __global const storage_t* n_0, __global const storage_t* n_i,
                           __global storage_t* out, const int n) {
  FOR_TEXELS(i) {
    const float4 a = LOAD4(n_0, i), b = LOAD4(n_i, i);
    float4 r = (float4)(0.0f, 0.0f, 0.0f, 1.0f);
    if (a.w > 0.0f && b.w > 0.0f) r = q_shortest_arc(a.xyz, b.xyz);
    const float4 carried = q_mul(q_mul(r, LOAD4(q_0, i)), q_conj(r));
    STORE4(q_mul(LOAD4(q_i, i), q_conj(carried)), out, i);
  }
}

__kernel void frame_carry(__global const storage_t* q, __global const storage_t* n_from,
                          __global const storage_t* n_to, __global storage_t* out, const int n) {
  FOR_TEXELS(i) {
    const float4 a = LOAD4(n_from, i), b = LOAD4(n_to, i);
    float4 v = LOAD4(q, i);
    if (a.w > 0.0f && b.w > 0.0f) {
      const float4 r = q_shortest_arc(a.xyz, b.xyz);
      v = q_mul(q_mul(r, v), q_conj(r));
    }
    STORE4(v, out, i);
  }
}

// planes: S quaternion tiles, finest first.
__kernel void compose(__global const storage_t* planes, __global storage_t* out, const int n,
                      const int scales) {
  FOR_TEXELS(i) {
    float4 Q = LOAD4(planes, i);
    for (int s = 1; s < scales; ++s) Q = q_mul(Q, LOAD4(planes, s * n + i));
    STORE4(Q, out, i);
  }
}

// details: K planes; regions: R planes (1 channel) or unused when R == 0; weights: K x max(R, 1).
__kernel void blend(__global const storage_t* details, __global const storage_t* regions,
                    __global storage_t* out, const int n, const int K, const int R,
                    __constant float* weights, const int nlerp) {
  FOR_TEXELS(i) {
    float3 sum_log = (float3)(0.0f);
    float4 sum_q = (float4)(0.0f);
    float total = 0.0f;
    for (int k = 0; k < K; ++k) {
      float w = 0.0f;
      if (R == 0) {
        w = weights[k];
      } else {
        for (int r = 0; r < R; ++r) w += LOAD1(regions, r * n + i) * weights[k * R + r];
      }
      const float4 q = LOAD4(details, k * n + i);
      if (nlerp) {
        sum_q += w * q_canonical(q);
        total += w;
      } else {
        sum_log += w * q_log(q);
      }
    }
    float4 result;
    if (nlerp) {
      sum_q.w += fmax(0.0f, 1.0f - total);
      result = q_normalize(sum_q);
    } else {
      result = q_exp(sum_log);
    }
    STORE4(result, out, i);
  }
}

__kernel void gain(__global const storage_t* q, __global storage_t* out, const int n,
                   const float g) {
  FOR_TEXELS(i) { STORE4(q_exp(g * q_log(LOAD4(q, i))), out, i); }
}

// normals: float4 (n, support); t: 1 channel, used when has_t.
__kernel void apply(__global const storage_t* normals, __global const storage_t* Q,
                    __global const storage_t* t, __global storage_t* out, const int n,
                    const int has_t) {
  FOR_TEXELS(i) {
    float4 v = LOAD4(normals, i);
    if (v.w > 0.0f) {
      float4 q = LOAD4(Q, i);
      if (has_t) q = q_exp(LOAD1(t, i) * q_log(q));
      v.xyz = q_rotate(q, v.xyz);
    }
    STORE4(v, out, i);
  }
}
