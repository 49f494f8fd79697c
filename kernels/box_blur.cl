// The box5 blur algorithm (ops/blur.hpp, numerics): five box passes along x, then five along
// y, each a running sum, so that the cost per texel does not grow with sigma. Texels outside
// the buffer count as zero, as in the direct blur.
//
// The running sums are exact: a pass of radius r sums its inputs in fixed point,
// round(v 2^S) as int with S = 28 - ceil(log2(2 r + 1)) (v clamped to [-4, 4], so no sum
// overflows), and writes (float) sum / (2 r + 1) / 2^S. A window's sum is then the same integer
// whichever texel the running sum started at, so that tiles and bands give the untiled result
// bit for bit (a float running sum drifts with the distance from its start), and the CPU
// reference (box_blur_reference) gives the same bits.
#include "common.cl"

inline int fixed_shift(const int r) {
  int b = 0;
  while ((1 << b) < 2 * r + 1) ++b;
  return 28 - b;
}
// Rounded half up as floor(x + 1/2): floor and the truncating conversion are vector
// instructions where a conversion rounding to nearest is not (PoCL made box5_h 7 times slower).
// x = v 2^S is exact, so x + 1/2 rounds the same whether or not it is contracted into an fma.
#define TO_FIXED(v, scale) convert_int4(floor(clamp((v), -4.0f, 4.0f) * (scale) + 0.5f))
#define TO_FIXED16(v, scale) convert_int16(floor(clamp((v), -4.0f, 4.0f) * (scale) + 0.5f))

// One box pass along a line of n texels starting at `start`, `stride` apart: a running sum of
// radius r. Texels outside the line count as zero. The input line lies `shift` texels further
// on in `in` than the output line in `out`.
inline void box_line(__global const storage_t* in, __global storage_t* out, const int start,
                     const int stride, const int n, const int r, const int shift) {
  const int S = fixed_shift(r);
  const float scale = ldexp(1.0f, S), unit = (1.0f / (2 * r + 1)) * ldexp(1.0f, -S);
  int4 sum = (int4)(0);
  for (int k = 0; k <= r && k < n; ++k) sum += TO_FIXED(LOAD4(in, shift + start + k * stride), scale);
  for (int k = 0; k < n; ++k) {
    STORE4(convert_float4(sum) * unit, out, start + k * stride);
    if (k + r + 1 < n) sum += TO_FIXED(LOAD4(in, shift + start + (k + r + 1) * stride), scale);
    if (k - r >= 0) sum -= TO_FIXED(LOAD4(in, shift + start + (k - r) * stride), scale);
  }
}

// The same pass over four adjacent lines at once (start, start + next, ...): four independent
// running sums in one loop, which PoCL runs four times as fast as four loops one after another.
// A texel of each of four lines `next` apart as one float16, so that the four sums convert and
// add as one vector (four int4 sums made box5_h several times slower on PoCL).
inline float16 load_x4(__global const storage_t* in, const int o, const int next) {
  return (float16)(LOAD4(in, o), LOAD4(in, o + next), LOAD4(in, o + 2 * next),
                   LOAD4(in, o + 3 * next));
}
inline void store_x4(const float16 v, __global storage_t* out, const int o, const int next) {
  STORE4(v.s0123, out, o);
  STORE4(v.s4567, out, o + next);
  STORE4(v.s89ab, out, o + 2 * next);
  STORE4(v.scdef, out, o + 3 * next);
}

inline void box_line_x4(__global const storage_t* in, __global storage_t* out, const int start,
                        const int next, const int stride, const int n, const int r,
                        const int shift) {
  const int S = fixed_shift(r);
  const float scale = ldexp(1.0f, S), unit = (1.0f / (2 * r + 1)) * ldexp(1.0f, -S);
  int16 sum = (int16)(0);
  for (int k = 0; k <= r && k < n; ++k)
    sum += TO_FIXED16(load_x4(in, shift + start + k * stride, next), scale);
  for (int k = 0; k < n; ++k) {
    const int o = start + k * stride;
    store_x4(convert_float16(sum) * unit, out, o, next);
    if (k + r + 1 < n) sum += TO_FIXED16(load_x4(in, shift + o + (r + 1) * stride, next), scale);
    if (k - r >= 0) sum -= TO_FIXED16(load_x4(in, shift + o - r * stride, next), scale);
  }
}

// Four adjacent columns (texels x .. x + 3 of each row, one float16 load): the vertical pass's
// fast path, the texels of a row being contiguous.
inline void box_column_x4(__global const storage_t* in, __global storage_t* out, const int x,
                          const int w, const int h, const int r) {
  const int S = fixed_shift(r);
  const float scale = ldexp(1.0f, S), unit = (1.0f / (2 * r + 1)) * ldexp(1.0f, -S);
  int16 sum = (int16)(0);
  for (int y = 0; y <= r && y < h; ++y) sum += TO_FIXED16(LOAD16(in, 4 * (y * w + x)), scale);
  for (int y = 0; y < h; ++y) {
    STORE16(convert_float16(sum) * unit, out, 4 * (y * w + x));
    if (y + r + 1 < h) sum += TO_FIXED16(LOAD16(in, 4 * ((y + r + 1) * w + x)), scale);
    if (y - r >= 0) sum -= TO_FIXED16(LOAD16(in, 4 * ((y - r) * w + x)), scale);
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
    const int S = fixed_shift(r4);
    const float scale = ldexp(1.0f, S), unit = (1.0f / (2 * r4 + 1)) * ldexp(1.0f, -S);
    int16 sum = (int16)(0);
    for (int y = 0; y <= r4 && y < h; ++y) sum += TO_FIXED16(LOAD16(a, 4 * (y * w + x0)), scale);
    for (int y = 0; y < y_to; ++y) {
      if (y >= y_from) {
        const float16 v = convert_float16(sum) * unit;
        const int o = (y - y_from) * out_w + i0;
        STORE4(finish(v.s0123), out, o);
        STORE4(finish(v.s4567), out, o + 1);
        STORE4(finish(v.s89ab), out, o + 2);
        STORE4(finish(v.scdef), out, o + 3);
      }
      if (y + r4 + 1 < h) sum += TO_FIXED16(LOAD16(a, 4 * ((y + r4 + 1) * w + x0)), scale);
      if (y - r4 >= 0) sum -= TO_FIXED16(LOAD16(a, 4 * ((y - r4) * w + x0)), scale);
    }
    return;
  }
  for (int i = i0; i < x_count; ++i) {
    const int x = x_from + i;
    box_line(a, b, x, w, h, r0, 0);
    box_line(b, a, x, w, h, r1, 0);
    box_line(a, b, x, w, h, r2, 0);
    box_line(b, a, x, w, h, r3, 0);
    const int S = fixed_shift(r4);
    const float scale = ldexp(1.0f, S), unit = (1.0f / (2 * r4 + 1)) * ldexp(1.0f, -S);
    int4 sum = (int4)(0);
    for (int y = 0; y <= r4 && y < h; ++y) sum += TO_FIXED(LOAD4(a, y * w + x), scale);
    for (int y = 0; y < y_to; ++y) {
      if (y >= y_from) STORE4(finish(convert_float4(sum) * unit), out, (y - y_from) * out_w + i);
      if (y + r4 + 1 < h) sum += TO_FIXED(LOAD4(a, (y + r4 + 1) * w + x), scale);
      if (y - r4 >= 0) sum -= TO_FIXED(LOAD4(a, (y - r4) * w + x), scale);
    }
  }
}
