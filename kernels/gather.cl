// A moving mesh's bakes as gathers (ops/gather.hpp): work-item k handles entry k of a table made
// once per layout (mesh/texel_binding.hpp). Maps are float with C channels; texel indices are
// y * size + x. The CPU references are mesh::gather_normals, mesh::resample, the padding plans'
// raster::apply_padding and mesh::tangent_space_map with a binding.
//
// The references accumulate in double and round once to float; so do these where the device has
// double arithmetic (-DGATHER_FP64, cl_khr_fp64), else they accumulate in float. It matters where
// a resampled normal is short (taps facing apart across the atlas's charts): there the float
// error of the sum, relative to its length, turns the normal by up to 1e-4 degrees.
#include "common.cl"

#ifdef GATHER_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#define REAL3(v) convert_double3(v)
#define REAL(v) ((double)(v))
#define DEGENERATE_DET 1e-12
#else
typedef float real;
typedef float3 real3;
#define REAL3(v) (v)
#define REAL(v) (v)
#define DEGENERATE_DET 1e-12f
#endif
#define R0 ((real)0)
#define R1 ((real)1)

// Bound texel k: the normalized blend of its triangle's three vertex normals (3 floats each); a
// fourth channel, where C is 4, is the support (1 on the bound texels).
__kernel void gather_normals(__global const uint* texel, __global const uint* corner,
                             __global const float* weight, __global const float* normals,
                             __global float* out, const int n, const int C) {
  const int k = (int)get_global_id(0);
  if (k >= n) return;
  const real3 v = REAL(weight[3 * k]) * REAL3(vload3(corner[3 * k], normals)) +
                  REAL(weight[3 * k + 1]) * REAL3(vload3(corner[3 * k + 1], normals)) +
                  REAL(weight[3 * k + 2]) * REAL3(vload3(corner[3 * k + 2], normals));
  const real l = sqrt(dot(v, v));
  const float3 u = l > R0 ? convert_float3(v / l) : (float3)(0.0f);
  __global float* t = out + (size_t)texel[k] * (size_t)C;
  t[0] = u.x;
  t[1] = u.y;
  t[2] = u.z;
  if (C == 4) t[3] = 1.0f;
}

// One round of a padding plan: padded texels first .. first + n, each the mean of its sources
// over the first P of C channels (renorm: a normal map, whose first three channels' sum is
// normalized instead; a fourth still takes the mean).
__kernel void pad_round(__global const uint* texel, __global const uint* begin,
                        __global const uint* source, __global float* m, const int first,
                        const int n, const int C, const int P, const int renorm) {
  const int j = (int)get_global_id(0);
  if (j >= n) return;
  const int k = first + j;
  const uint b = begin[k], e = begin[k + 1];
  real sum[4] = {R0, R0, R0, R0};
  for (uint s = b; s < e; ++s) {
    __global const float* from = m + (size_t)source[s] * (size_t)C;
    for (int c = 0; c < P; ++c) sum[c] += REAL(from[c]);
  }
  const real mean = R1 / (real)(e - b);
  real scale = mean;
  if (renorm) {
    const real s2 = sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2];
    scale = s2 > R0 ? R1 / sqrt(s2) : R0;
  }
  __global float* to = m + (size_t)texel[k] * (size_t)C;
  for (int c = 0; c < P; ++c) to[c] = (float)(sum[c] * (c < 3 ? scale : mean));
}

// Own texel k: the bilinear sample of the atlas map at its four taps ((x0, y0), (x1, y0),
// (x0, y1), (x1, y1)) with fractions (fx, fy); C channels in both maps.
__kernel void resample_taps(__global const uint* texel, __global const uint* tap,
                            __global const float* fraction, __global const float* atlas,
                            __global float* out, const int n, const int C) {
  const int k = (int)get_global_id(0);
  if (k >= n) return;
  const real fx = REAL(fraction[2 * k]), fy = REAL(fraction[2 * k + 1]);
  __global const float* a = atlas + (size_t)tap[4 * k] * (size_t)C;
  __global const float* b = atlas + (size_t)tap[4 * k + 1] * (size_t)C;
  __global const float* c = atlas + (size_t)tap[4 * k + 2] * (size_t)C;
  __global const float* d = atlas + (size_t)tap[4 * k + 3] * (size_t)C;
  __global float* t = out + (size_t)texel[k] * (size_t)C;
  for (int i = 0; i < C; ++i)
    t[i] = (float)((R1 - fy) * ((R1 - fx) * REAL(a[i]) + fx * REAL(b[i])) +
                   fy * ((R1 - fx) * REAL(c[i]) + fx * REAL(d[i])));
}

// Texel i of a frame in the own UVs (mesh::rotate_own_normals): `from` holds the own normals
// with their support, `to` the details' rotation resampled from the atlas (zero where the atlas
// does not reach). Where `to` holds a rotation, the own normal turned by it; elsewhere
// the own normal as it is. The support is the own normals'. In `to`.
__kernel void rotate_own_normals(__global float* to, __global const float* from, const int n) {
  const int i = (int)get_global_id(0);
  if (i >= n) return;
  const float4 r = vload4(i, to);
  const float4 own = vload4(i, from);
  const real rx = REAL(r.x), ry = REAL(r.y), rz = REAL(r.z), rw = REAL(r.w);
  const real l2 = rx * rx + ry * ry + rz * rz + rw * rw;
  if (!(l2 > (real)1e-12)) {
    vstore4(own, i, to);
    return;
  }
  const real inv = R1 / sqrt(l2);
  const real3 u = (real3)(rx * inv, ry * inv, rz * inv);
  const real w = rw * inv;
  const real3 v = REAL3(own.xyz);
  const real3 t = (real)2 * cross(u, v);
  const real3 turned = v + w * t + cross(u, t);
  vstore4((float4)(convert_float3(turned), own.w), i, to);
}

// Bound texel k: the object-space normal at that texel (C_in channels, xyz used) encoded against
// the frame interpolated from its triangle's corners (tangents: xyz and the bitangent's sign per
// corner; the corners' unit normals through corner_normal), as a renderer's rasterizer hands it
// to the pixel shader: T and N interpolated, not renormalized, B = sign * cross(N, T). The exact
// inverse of the decoding, then unit length; a degenerate frame leaves the texel straight up.
__kernel void encode_tangent_space(__global const uint* texel, __global const uint* triangle,
                                   __global const float* weight, __global const float* tangents,
                                   __global const uint* corner_normal,
                                   __global const float* unit_normals,
                                   __global const float* object, const int C_in,
                                   __global float* out, const int n, const int y_down) {
  const int k = (int)get_global_id(0);
  if (k >= n) return;
  const uint tri = triangle[k];
  real3 t = (real3)(R0), nn = (real3)(R0);
  real sign = R0;
  for (int c = 0; c < 3; ++c) {
    const real w = REAL(weight[3 * k + c]);
    const float4 tg = vload4(3 * tri + c, tangents);
    t += w * REAL3(tg.xyz);
    nn += w * REAL3(vload3(corner_normal[3 * tri + c], unit_normals));
    sign += w * REAL(tg.w);
  }
  const real3 b = (sign < R0 ? -R1 : R1) * cross(nn, t);
  const size_t at = (size_t)texel[k];
  const real3 target = REAL3(vload3(0, object + at * (size_t)C_in));
  // M = (t b n) as columns; its inverse's rows are cross(b, n), cross(n, t), cross(t, b) / det.
  const real3 r0 = cross(b, nn), r1 = cross(nn, t), r2 = cross(t, b);
  const real det = dot(t, r0);
  real3 v = (real3)(R0, R0, R1);
  if (fabs(det) > DEGENERATE_DET) v = (real3)(dot(r0, target), dot(r1, target), dot(r2, target)) / det;
  const real l = sqrt(dot(v, v));
  if (!isfinite(l) || l == R0)
    v = (real3)(R0, R0, R1);
  else
    v /= l;
  float3 ts = convert_float3(v);
  if (y_down) ts.y = -ts.y;
  vstore4((float4)(ts, 1.0f), at, out);
}
