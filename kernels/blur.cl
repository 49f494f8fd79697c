// Separable Gaussian blur of float4 maps (ops/blur.hpp), two passes over one tile buffer.
// -DRADIUS: ceil(3 sigma); weights[2 RADIUS + 1] in constant memory. Texels outside the buffer
// count as zero: a buffer edge is either the map's edge (off the surface) or at least RADIUS
// away from every texel that is kept, so tiles give the untiled result.
#include "common.cl"

// Ops always pass -DRADIUS; this default only lets the file build alone (furrow kernels).
#ifndef RADIUS
#define RADIUS 6
#endif

// Horizontal pass over the whole w x h buffer; TPI consecutive texels per work-item.
__kernel void blur_h(__global const storage_t* in, __global storage_t* out, const int w,
                     const int h, __constant float* weights) {
  const int x0 = (int)get_global_id(0) * TPI;
  const int y = (int)get_global_id(1);
  if (y >= h || x0 >= w) return;
  float4 acc[TPI];
  for (int t = 0; t < TPI; ++t) acc[t] = (float4)(0.0f);
  const int row = y * w;
  for (int k = -RADIUS; k <= RADIUS; ++k) {
    const float wk = weights[k + RADIUS];
    for (int t = 0; t < TPI; ++t) {
      const int x = x0 + t + k;
      if (x >= 0 && x < w) acc[t] += wk * LOAD4(in, row + x);
    }
  }
  for (int t = 0; t < TPI; ++t)
    if (x0 + t < w) STORE4(acc[t], out, row + x0 + t);
}

// Vertical pass writing the core rectangle (ox, oy, cw, ch) of the w x h buffer into a dense
// cw x ch buffer; -DNORMALIZE_XYZ turns B into (normalize(B.xyz), B.w).
__kernel void blur_v(__global const storage_t* in, __global storage_t* out, const int w,
                     const int h, const int ox, const int oy, const int cw, const int ch,
                     __constant float* weights) {
  const int cx0 = (int)get_global_id(0) * TPI;
  const int cy = (int)get_global_id(1);
  if (cy >= ch || cx0 >= cw) return;
  float4 acc[TPI];
  for (int t = 0; t < TPI; ++t) acc[t] = (float4)(0.0f);
  const int y = cy + oy;
  for (int k = -RADIUS; k <= RADIUS; ++k) {
    const int yy = y + k;
    if (yy < 0 || yy >= h) continue;
    const float wk = weights[k + RADIUS];
    const int row = yy * w + ox + cx0;
    for (int t = 0; t < TPI; ++t)
      if (cx0 + t < cw) acc[t] += wk * LOAD4(in, row + t);
  }
  for (int t = 0; t < TPI; ++t) {
    if (cx0 + t >= cw) break;
    float4 v = acc[t];
#ifdef NORMALIZE_XYZ
    const float l = sqrt(dot(v.xyz, v.xyz));
    v.xyz = l > 0.0f ? (1.0f / l) * v.xyz : (float3)(0.0f);
#endif
    STORE4(v, out, cy * cw + cx0 + t);
  }
}
