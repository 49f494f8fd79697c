// Separable Gaussian blur of float4 maps (ops/blur.hpp), two passes over one tile buffer.
// -DRADIUS: ceil(3 sigma); weights[2 RADIUS + 1] in constant memory. Texels outside the buffer
// count as zero: a buffer edge is either the map's edge (off the surface) or at least RADIUS
// away from every texel that is kept, so tiles give the untiled result.
//
// Speed on PoCL, which does not vectorize float4 code across work-items
// (docs/performance.md 3.1): a work-item blurs four neighbouring texels at once as one float16,
// and the vertical pass slides a window of TPI rows in registers (one load per tap for TPI
// rows). Every output sums its taps in the order k = -RADIUS .. RADIUS with fma(), in the
// float16 and the per-texel (edge) paths alike, so the schedule and the tiling never change a
// bit of the result.
#include "common.cl"

// Ops always pass -DRADIUS; this default only lets the file build alone (furrow kernels).
#ifndef RADIUS
#define RADIUS 6
#endif

// Horizontal pass over h rows of width w, from `in` starting at texel `first` (the rows of a
// larger tile that the vertical pass needs) into the dense w x h `out`; work-item (i, y) makes
// texels 4i .. 4i+3.
__kernel void blur_h(__global const storage_t* in, __global storage_t* out, const int w,
                     const int h, __constant float* weights, const int first) {
  const int x0 = (int)get_global_id(0) * 4;
  const int y = (int)get_global_id(1);
  if (y >= h || x0 >= w) return;
  const int row = y * w;
  const int in_row = first + row;
  if (x0 - RADIUS >= 0 && x0 + 3 + RADIUS < w) {
    float16 acc = (float16)(0.0f);
    for (int k = 0; k <= 2 * RADIUS; ++k)
      acc = fma((float16)(weights[k]), LOAD16(in, 4 * (in_row + x0 - RADIUS + k)), acc);
    STORE16(acc, out, 4 * (row + x0));
    return;
  }
  for (int t = 0; t < 4 && x0 + t < w; ++t) {  // near the buffer's edges
    float4 acc = (float4)(0.0f);
    for (int k = 0; k <= 2 * RADIUS; ++k) {
      const int x = x0 + t - RADIUS + k;
      const float4 v = (x >= 0 && x < w) ? LOAD4(in, in_row + x) : (float4)(0.0f);
      acc = fma((float4)(weights[k]), v, acc);
    }
    STORE4(acc, out, row + x0 + t);
  }
}

#ifdef NORMALIZE_XYZ
float4 finish(float4 v) { return normalized_xyz(v); }
#else
float4 finish(float4 v) { return v; }
#endif

// Vertical pass writing the core rectangle (ox, oy, cw, ch) of the w x h buffer into a dense
// cw x ch buffer; work-item (i, j) makes texels 4i .. 4i+3 of rows j TPI .. j TPI + TPI - 1.
// -DNORMALIZE_XYZ turns B into (normalize(B.xyz), B.w).
__kernel void blur_v(__global const storage_t* in, __global storage_t* out, const int w,
                     const int h, const int ox, const int oy, const int cw, const int ch,
                     __constant float* weights) {
  const int cx0 = (int)get_global_id(0) * 4;
  const int cy0 = (int)get_global_id(1) * TPI;
  if (cx0 >= cw || cy0 >= ch) return;
  const int x = ox + cx0;
  const int y0 = oy + cy0;
  if (cx0 + 4 <= cw) {
    float16 acc[TPI], win[TPI];
    for (int t = 0; t < TPI; ++t) {
      acc[t] = (float16)(0.0f);
      const int y = y0 - RADIUS + t;
      win[t] = (y >= 0 && y < h) ? LOAD16(in, 4 * (y * w + x)) : (float16)(0.0f);
    }
    for (int k = 0; k <= 2 * RADIUS; ++k) {
      const float16 wk = (float16)(weights[k]);
      for (int t = 0; t < TPI; ++t) acc[t] = fma(wk, win[t], acc[t]);
      for (int t = 0; t + 1 < TPI; ++t) win[t] = win[t + 1];
      const int y = y0 - RADIUS + k + TPI;
      win[TPI - 1] = (y >= 0 && y < h) ? LOAD16(in, 4 * (y * w + x)) : (float16)(0.0f);
    }
    for (int t = 0; t < TPI && cy0 + t < ch; ++t) {
      const float16 v = acc[t];
      const int o = 4 * ((cy0 + t) * cw + cx0);
      STORE4(finish(v.s0123), out, o / 4);
      STORE4(finish(v.s4567), out, o / 4 + 1);
      STORE4(finish(v.s89ab), out, o / 4 + 2);
      STORE4(finish(v.scdef), out, o / 4 + 3);
    }
    return;
  }
  for (int t = 0; t < TPI && cy0 + t < ch; ++t)  // the last texels of a row
    for (int c = 0; cx0 + c < cw && c < 4; ++c) {
      float4 acc = (float4)(0.0f);
      for (int k = 0; k <= 2 * RADIUS; ++k) {
        const int y = y0 + t - RADIUS + k;
        const float4 v = (y >= 0 && y < h) ? LOAD4(in, y * w + x + c) : (float4)(0.0f);
        acc = fma((float4)(weights[k]), v, acc);
      }
      STORE4(finish(acc), out, (cy0 + t) * cw + cx0 + c);
    }
}
