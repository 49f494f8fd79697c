// The box5 blur algorithm (ops/blur.hpp, numerics): five box passes along x, then five along
// y, each a running sum, so that the cost per texel does not grow with sigma. Texels outside
// the buffer count as zero, as in the direct blur; sums run in the same order as the CPU
// reference (box_blur_reference).
#include "common.cl"

// One box pass along a line of n texels starting at `start`, `stride` apart: a running sum of
// radius r. Texels outside the line count as zero. The input line lies `shift` texels further
// on in `in` than the output line in `out`.
inline void box_line(__global const storage_t* in, __global storage_t* out, const int start,
                     const int stride, const int n, const int r, const int shift) {
  const float inv = 1.0f / (2 * r + 1);
  float4 sum = (float4)(0.0f);
  for (int k = 0; k <= r && k < n; ++k) sum += LOAD4(in, shift + start + k * stride);
  for (int k = 0; k < n; ++k) {
    STORE4(sum * inv, out, start + k * stride);
    if (k + r + 1 < n) sum += LOAD4(in, shift + start + (k + r + 1) * stride);
    if (k - r >= 0) sum -= LOAD4(in, shift + start + (k - r) * stride);
  }
}

// The same pass over four adjacent lines at once (start, start + next, ...): four independent
// running sums in one loop, which PoCL runs four times as fast as four loops one after another.
inline void box_line_x4(__global const storage_t* in, __global storage_t* out, const int start,
                        const int next, const int stride, const int n, const int r,
                        const int shift) {
  const float inv = 1.0f / (2 * r + 1);
  float4 s0 = (float4)(0.0f), s1 = s0, s2 = s0, s3 = s0;
  for (int k = 0; k <= r && k < n; ++k) {
    const int o = shift + start + k * stride;
    s0 += LOAD4(in, o), s1 += LOAD4(in, o + next), s2 += LOAD4(in, o + 2 * next),
        s3 += LOAD4(in, o + 3 * next);
  }
  for (int k = 0; k < n; ++k) {
    const int o = start + k * stride;
    STORE4(s0 * inv, out, o), STORE4(s1 * inv, out, o + next), STORE4(s2 * inv, out, o + 2 * next),
        STORE4(s3 * inv, out, o + 3 * next);
    if (k + r + 1 < n) {
      const int p = shift + o + (r + 1) * stride;
      s0 += LOAD4(in, p), s1 += LOAD4(in, p + next), s2 += LOAD4(in, p + 2 * next),
          s3 += LOAD4(in, p + 3 * next);
    }
    if (k - r >= 0) {
      const int m = shift + o - r * stride;
      s0 -= LOAD4(in, m), s1 -= LOAD4(in, m + next), s2 -= LOAD4(in, m + 2 * next),
          s3 -= LOAD4(in, m + 3 * next);
    }
  }
}

// Four adjacent columns (texels x .. x + 3 of each row, one float16 load): the vertical pass's
// fast path, the texels of a row being contiguous.
inline void box_column_x4(__global const storage_t* in, __global storage_t* out, const int x,
                          const int w, const int h, const int r) {
  const float inv = 1.0f / (2 * r + 1);
  float16 sum = (float16)(0.0f);
  for (int y = 0; y <= r && y < h; ++y) sum += LOAD16(in, 4 * (y * w + x));
  for (int y = 0; y < h; ++y) {
    STORE16(sum * inv, out, 4 * (y * w + x));
    if (y + r + 1 < h) sum += LOAD16(in, 4 * ((y + r + 1) * w + x));
    if (y - r >= 0) sum -= LOAD16(in, 4 * ((y - r) * w + x));
  }
}

// The five passes along x of one row of the w x h buffer, in -> a -> b -> a -> b -> a: one
// work-item does all five on its row, so the row stays in the core's cache between passes
// (five kernels, one pass each, went through memory ten times per tile).
// A work-item takes four rows (y0 = 4 * id); the last may have fewer. The rows are read from
// `in` starting at texel `first` (the rows of a larger tile the vertical passes need).
__kernel void box5_h(__global const storage_t* in, __global storage_t* a, __global storage_t* b,
                     const int w, const int h, const int r0, const int r1, const int r2,
                     const int r3, const int r4, const int first) {
  const int y0 = 4 * (int)get_global_id(0);
  if (y0 >= h) return;
  if (y0 + 4 <= h) {
    const int row = y0 * w;
    box_line_x4(in, a, row, w, 1, w, r0, first);
    box_line_x4(a, b, row, w, 1, w, r1, 0);
    box_line_x4(b, a, row, w, 1, w, r2, 0);
    box_line_x4(a, b, row, w, 1, w, r3, 0);
    box_line_x4(b, a, row, w, 1, w, r4, 0);
    return;
  }
  for (int y = y0; y < h; ++y) {
    const int row = y * w;
    box_line(in, a, row, 1, w, r0, first);
    box_line(a, b, row, 1, w, r1, 0);
    box_line(b, a, row, 1, w, r2, 0);
    box_line(a, b, row, 1, w, r3, 0);
    box_line(b, a, row, 1, w, r4, 0);
  }
}

#ifdef NORMALIZE_XYZ
float4 finish(float4 v) {
  return normalized_xyz(v);
}
#else
float4 finish(float4 v) {
  return v;
}
#endif

// The five passes along y of column x_from + i of the w x h buffer: a -> b -> a -> b -> a, then
// the last pass from a into `out`, rows [y_from, y_to) only, at row pitch out_w and column i
// (the tile's core), normalized with -DNORMALIZE_XYZ. Columns are independent, so only the
// core's are done. `a` holds the passes along x and is overwritten.
__kernel void box5_v(__global storage_t* a, __global storage_t* b, __global storage_t* out,
                     const int w, const int h, const int x_from, const int x_count,
                     const int y_from, const int y_to, const int out_w, const int r0, const int r1,
                     const int r2, const int r3, const int r4) {
  const int i0 = 4 * (int)get_global_id(0);  // four columns a work-item; the last may have fewer
  if (i0 >= x_count) return;
  const int x0 = x_from + i0;
  if (i0 + 4 <= x_count) {
    box_column_x4(a, b, x0, w, h, r0);
    box_column_x4(b, a, x0, w, h, r1);
    box_column_x4(a, b, x0, w, h, r2);
    box_column_x4(b, a, x0, w, h, r3);
    const float inv = 1.0f / (2 * r4 + 1);
    float16 sum = (float16)(0.0f);
    for (int y = 0; y <= r4 && y < h; ++y) sum += LOAD16(a, 4 * (y * w + x0));
    for (int y = 0; y < y_to; ++y) {
      if (y >= y_from) {
        const float16 v = sum * inv;
        const int o = (y - y_from) * out_w + i0;
        STORE4(finish(v.s0123), out, o);
        STORE4(finish(v.s4567), out, o + 1);
        STORE4(finish(v.s89ab), out, o + 2);
        STORE4(finish(v.scdef), out, o + 3);
      }
      if (y + r4 + 1 < h) sum += LOAD16(a, 4 * ((y + r4 + 1) * w + x0));
      if (y - r4 >= 0) sum -= LOAD16(a, 4 * ((y - r4) * w + x0));
    }
    return;
  }
  for (int i = i0; i < x_count; ++i) {
    const int x = x_from + i;
    box_line(a, b, x, w, h, r0, 0);
    box_line(b, a, x, w, h, r1, 0);
    box_line(a, b, x, w, h, r2, 0);
    box_line(b, a, x, w, h, r3, 0);
    const float inv = 1.0f / (2 * r4 + 1);
    float4 sum = (float4)(0.0f);
    for (int y = 0; y <= r4 && y < h; ++y) sum += LOAD4(a, y * w + x);
    for (int y = 0; y < y_to; ++y) {
      if (y >= y_from) STORE4(finish(sum * inv), out, (y - y_from) * out_w + i);
      if (y + r4 + 1 < h) sum += LOAD4(a, (y + r4 + 1) * w + x);
      if (y - r4 >= 0) sum -= LOAD4(a, (y - r4) * w + x);
    }
  }
}
