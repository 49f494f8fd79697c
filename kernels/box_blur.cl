// The box5 blur algorithm (ops/blur.hpp, numerics): five box passes along x, then five along
// y, each a running sum, so that the cost per texel does not grow with sigma. -DRADIUS is the
// pass's box radius. Texels outside the buffer count as zero, as in the direct blur; sums run in
// the same order as the CPU reference (box_blur_reference).
#include "common.cl"

#ifndef RADIUS
#define RADIUS 3
#endif

// One work-item per row of the w x h buffer.
__kernel void box_h(__global const storage_t* in, __global storage_t* out, const int w,
                    const int h) {
  const int y = (int)get_global_id(0);
  if (y >= h) return;
  const int row = y * w;
  const float inv = 1.0f / (2 * RADIUS + 1);
  float4 sum = (float4)(0.0f);
  for (int x = 0; x <= RADIUS && x < w; ++x) sum += LOAD4(in, row + x);
  for (int x = 0; x < w; ++x) {
    STORE4(sum * inv, out, row + x);
    if (x + RADIUS + 1 < w) sum += LOAD4(in, row + x + RADIUS + 1);
    if (x - RADIUS >= 0) sum -= LOAD4(in, row + x - RADIUS);
  }
}

#ifdef NORMALIZE_XYZ
float4 finish(float4 v) { return normalized_xyz(v); }
#else
float4 finish(float4 v) { return v; }
#endif

// One work-item per column x of the w x h buffer, writing rows [y_from, y_to) of it into `out`
// at rows shifted by -y_from and columns shifted by -x_from, with a row pitch of out_w (the
// last pass writes the tile's core; the others the whole buffer). -DFINISH normalizes.
__kernel void box_v(__global const storage_t* in, __global storage_t* out, const int w,
                    const int h, const int x_from, const int x_count, const int y_from,
                    const int y_to, const int out_w) {
  const int i = (int)get_global_id(0);
  if (i >= x_count) return;
  const int x = x_from + i;
  const float inv = 1.0f / (2 * RADIUS + 1);
  float4 sum = (float4)(0.0f);
  for (int y = 0; y <= RADIUS && y < h; ++y) sum += LOAD4(in, y * w + x);
  for (int y = 0; y < y_to; ++y) {
    if (y >= y_from) {
#ifdef FINISH
      STORE4(finish(sum * inv), out, (y - y_from) * out_w + i);
#else
      STORE4(sum * inv, out, (y - y_from) * out_w + i);
#endif
    }
    if (y + RADIUS + 1 < h) sum += LOAD4(in, (y + RADIUS + 1) * w + x);
    if (y - RADIUS >= 0) sum -= LOAD4(in, (y - RADIUS) * w + x);
  }
}
