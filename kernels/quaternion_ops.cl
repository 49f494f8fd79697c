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

// The blend weight of expression k at texels first .. first+15: weights[k] without regions,
// else sum_r regions[r] * weights[k * R + r].
float16 blend_weight16(__global const storage_t* regions, const int first, const int n,
                       const int k, const int R, __constant float* weights) {
  float16 w = (float16)(0.0f);
  if (R == 0) {
    w = (float16)(weights[k]);
  } else {
    for (int r = 0; r < R; ++r) {
      float ws[16];
      for (int t = 0; t < 16; ++t) ws[t] = first + t < n ? LOAD1(regions, r * n + first + t) : 0.0f;
      w += vload16(0, ws) * weights[k * R + r];
    }
  }
  return w;
}

// The nlerp's end: the identity's share max(0, 1 - total) added, normalized (the identity where
// the sum vanishes).
quat16 nlerp_finish16(quat16 sum_q, const float16 total) {
  sum_q.w += fmax((float16)(0.0f), 1.0f - total);
  const float16 len =
      sqrt(sum_q.x * sum_q.x + sum_q.y * sum_q.y + sum_q.z * sum_q.z + sum_q.w * sum_q.w);
  const int16 zero = len <= 0.0f;
  quat16 result;
  result.x = select(sum_q.x / len, (float16)(0.0f), zero);
  result.y = select(sum_q.y / len, (float16)(0.0f), zero);
  result.z = select(sum_q.z / len, (float16)(0.0f), zero);
  result.w = select(sum_q.w / len, (float16)(1.0f), zero);
  return result;
}

// details: K planes; regions: R planes (1 channel) or unused when R == 0; weights: K x max(R, 1).
// Sixteen texels per work-item whatever the schedule (quat16), so that every texel takes the
// same vector code and tiling never changes a bit.
__kernel void blend(__global const storage_t* details, __global const storage_t* regions,
                    __global storage_t* out, const int n, const int K, const int R,
                    __constant float* weights, const int nlerp) {
  const int first = (int)get_global_id(0) * 16;
  if (first >= n) return;
  vec16 sum_log = {(float16)(0.0f), (float16)(0.0f), (float16)(0.0f)};
  quat16 sum_q = {(float16)(0.0f), (float16)(0.0f), (float16)(0.0f), (float16)(0.0f)};
  float16 total = (float16)(0.0f);
  for (int k = 0; k < K; ++k) {
    const float16 w = blend_weight16(regions, first, n, k, R, weights);
    const quat16 q = q16_load(details + 4 * k * n, first, n);
    if (nlerp) {
      const float16 sg = select((float16)(1.0f), (float16)(-1.0f), q.w < 0.0f);
      sum_q.x += w * sg * q.x;
      sum_q.y += w * sg * q.y;
      sum_q.z += w * sg * q.z;
      sum_q.w += w * sg * q.w;
      total += w;
    } else {
      const vec16 l = q16_log(q);
      sum_log.x += w * l.x;
      sum_log.y += w * l.y;
      sum_log.z += w * l.z;
    }
  }
  quat16 result;
  if (nlerp) {
    result = nlerp_finish16(sum_q, total);
  } else {
    result = q16_exp(sum_log);
  }
  q16_store(result, out, first, n);
}

// Sixteen texels per work-item whatever the schedule, as blend.
__kernel void gain(__global const storage_t* q, __global storage_t* out, const int n,
                   const float g) {
  const int first = (int)get_global_id(0) * 16;
  if (first >= n) return;
  vec16 l = q16_log(q16_load(q, first, n));
  l.x *= g;
  l.y *= g;
  l.z *= g;
  q16_store(q16_exp(l), out, first, n);
}

// normals: float4 (n, support); t: 1 channel, used when has_t.
__kernel void apply(__global const storage_t* normals, __global const storage_t* Q,
                    __global const storage_t* t, __global storage_t* out, const int n,
                    const int has_t) {
  FOR_TEXELS(i) {
    float4 v = LOAD4(normals, i);
    if (v.w > 0.0f) {
      float4 q = LOAD4(Q, i);
      // Q^1 is Q: the log and exp (an atan2, a sin and a cos) only where the weight is not
      // whole, the face's borders; inside, where it is 1, Q as it is (apply_reference too).
      if (has_t) {
        const float tw = LOAD1(t, i);
        if (tw != 1.0f) q = q_exp(tw * q_log(q));
      }
      v.xyz = q_rotate(q, v.xyz);
    }
    STORE4(v, out, i);
  }
}

// The rotation apply turns texel i's normal by: Q^t where the support is positive, canonical
// (w >= 0, the same rotation), so that a bilinear blend of neighbours' rotations (the resampling
// into the own UVs) does not cancel; none (zero) elsewhere, so that a blend's taps off the
// surface add nothing and its covered taps, made unit, give the detail whole at the surface's
// edges. The same q as apply's, bit for bit.
__kernel void weighted_rotation(__global const storage_t* normals, __global const storage_t* Q,
                                __global const storage_t* t, __global storage_t* out, const int n,
                                const int has_t) {
  FOR_TEXELS(i) {
    const float4 v = LOAD4(normals, i);
    float4 q = (float4)(0.0f);
    if (v.w > 0.0f) {
      q = LOAD4(Q, i);
      if (has_t) {
        const float tw = LOAD1(t, i);
        if (tw != 1.0f) q = q_exp(tw * q_log(q));
      }
      q = q_canonical(q);
    }
    STORE4(q, out, i);
  }
}

// --- On logs (3 channels: log q, ops/quaternion_log_ops.hpp), what the detail files hold.

// Carrying a detail into another frame turns its log: log(r q conj(r)) = r (log q) conj(r).
__kernel void frame_carry_log(__global const storage_t* l, __global const storage_t* n_from,
                              __global const storage_t* n_to, __global storage_t* out,
                              const int n) {
  FOR_TEXELS(i) {
    const float4 a = LOAD4(n_from, i), b = LOAD4(n_to, i);
    float3 v = LOAD3(l, i);
    if (a.w > 0.0f && b.w > 0.0f) v = q_rotate(q_shortest_arc(a.xyz, b.xyz), v);
    STORE3(v, out, i);
  }
}

// logs: K planes (3 channels); regions and weights as blend's. Log mode: exp(g sum_i w_i l_i),
// one exp per texel; nlerp mode: blend's nlerp of exp(l_i), then the gain as exp(g log q).
// Sixteen texels per work-item whatever the schedule, as blend.
__kernel void blend_logs(__global const storage_t* logs, __global const storage_t* regions,
                         __global storage_t* out, const int n, const int K, const int R,
                         __constant float* weights, const int nlerp, const float g) {
  const int first = (int)get_global_id(0) * 16;
  if (first >= n) return;
  vec16 sum_log = {(float16)(0.0f), (float16)(0.0f), (float16)(0.0f)};
  quat16 sum_q = {(float16)(0.0f), (float16)(0.0f), (float16)(0.0f), (float16)(0.0f)};
  float16 total = (float16)(0.0f);
  for (int k = 0; k < K; ++k) {
    const float16 w = blend_weight16(regions, first, n, k, R, weights);
    const vec16 l = v16_load(logs + 3 * k * n, first, n);
    if (nlerp) {
      const quat16 q = q16_exp(l);  // w = cos|l| >= 0: a log is taken on the canonical sign
      sum_q.x += w * q.x;
      sum_q.y += w * q.y;
      sum_q.z += w * q.z;
      sum_q.w += w * q.w;
      total += w;
    } else {
      sum_log.x += w * l.x;
      sum_log.y += w * l.y;
      sum_log.z += w * l.z;
    }
  }
  quat16 result;
  if (nlerp) {
    result = nlerp_finish16(sum_q, total);
    if (g != 1.0f) {
      vec16 u = q16_log(result);
      u.x *= g;
      u.y *= g;
      u.z *= g;
      result = q16_exp(u);
    }
  } else {
    sum_log.x *= g;
    sum_log.y *= g;
    sum_log.z *= g;
    result = q16_exp(sum_log);
  }
  q16_store(result, out, first, n);
}

// --- Precision: a host map held in the other precision, brought to the storage precision on the
// device (the setup's half details under float storage, ops::TileChain::upload). Sixteen values
// per work-item (one vector load and store: PoCL does not vectorize across work-items); n counts
// values, not texels. Half to float is exact; float to half rounds to nearest even, as
// map::float_to_half does.
__kernel void widen_half(__global const half* in, __global storage_t* out, const int n) {
  const int first = (int)get_global_id(0) * 16;
  if (first + 16 <= n)
    STORE16(vload_half16(0, in + first), out, first);
  else
    for (int i = first; i < n; ++i) STORE1(vload_half(i, in), out, i);
}

__kernel void narrow_float(__global const float* in, __global storage_t* out, const int n) {
  const int first = (int)get_global_id(0) * 16;
  if (first + 16 <= n)
    STORE16(vload16(0, in + first), out, first);
  else
    for (int i = first; i < n; ++i) STORE1(in[i], out, i);
}

// A band of a map held by tiles (map::SparseMap): band texel i (rows y0.. of the map, `width`
// wide) from the stored tile that holds it, zero where none is stored. compact: the band's
// stored tiles, T * T texels each; index: per tile of the band's tile rows (tiles_x a row, from
// tile row ty0), the tile's place in compact, or -1. C channels; n the band's texels.
__kernel void expand_tiles(__global const storage_t* compact, __global const int* index,
                           __global storage_t* out, const int n, const int width, const int y0,
                           const int T, const int tiles_x, const int ty0, const int C) {
  FOR_TEXELS(i) {
    const int x = i % width, y = y0 + i / width;
    const int k = index[(y / T - ty0) * tiles_x + x / T];
    const int at = ((k * T + y % T) * T + x % T) * C;
    for (int c = 0; c < C; ++c) STORE1(k < 0 ? 0.0f : LOAD1(compact, at + c), out, i * C + c);
  }
}

// expand_tiles where the band's width and T are multiples of 16: work-item i copies texels
// 16 i .. 16 i + 15, a run inside one tile's row, as C runs of 16 values.
__kernel void expand_tiles16(__global const storage_t* compact, __global const int* index,
                             __global storage_t* out, const int n, const int width, const int y0,
                             const int T, const int tiles_x, const int ty0, const int C) {
  const int first = (int)get_global_id(0) * 16;
  if (first >= n) return;
  const int x = first % width, y = y0 + first / width;
  const int k = index[(y / T - ty0) * tiles_x + x / T];
  const int at = ((k * T + y % T) * T + x % T) * C;
  for (int c = 0; c < C; ++c)
    STORE16(k < 0 ? (float16)(0.0f) : LOAD16(compact, at + 16 * c), out, first * C + 16 * c);
}

// ops::supported_normals of a map holding its support in w (mesh::normal_and_support's form):
// (n / |n|, 1) where w > 0.5 and n is finite and not ~zero, else 0 (the blurs' N_0).
__kernel void supported_from_w(__global const storage_t* in, __global storage_t* out,
                               const int n) {
  FOR_TEXELS(i) {
    const float4 v = LOAD4(in, i);
    const float l2 = dot(v.xyz, v.xyz);
    float4 o = (float4)(0.0f);
    if (v.w > 0.5f && isfinite(l2) && l2 >= 1e-12f) o = (float4)(v.xyz * (1.0f / sqrt(l2)), 1.0f);
    STORE4(o, out, i);
  }
}
