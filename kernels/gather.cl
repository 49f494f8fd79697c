// A moving mesh's bakes as gathers (ops/gather.hpp): work-item k handles entry k of a table made
// once per layout (mesh/texel_binding.hpp). Maps are float with C channels; texel indices are
// y * size + x. The CPU references are mesh::gather_normals, mesh::resample, the padding plans'
// raster::apply_padding and mesh::tangent_space_map with a binding.
#include "common.cl"

// Bound texel k: the normalized blend of its triangle's three vertex normals (3 floats each); a
// fourth channel, where C is 4, is the support (1 on the bound texels).
__kernel void gather_normals(__global const uint* texel, __global const uint* corner,
                             __global const float* weight, __global const float* normals,
                             __global float* out, const int n, const int C) {
  const int k = (int)get_global_id(0);
  if (k >= n) return;
  const float3 v = weight[3 * k] * vload3(corner[3 * k], normals) +
                   weight[3 * k + 1] * vload3(corner[3 * k + 1], normals) +
                   weight[3 * k + 2] * vload3(corner[3 * k + 2], normals);
  const float l = sqrt(dot(v, v));
  const float3 u = l > 0.0f ? v / l : (float3)(0.0f);
  __global float* t = out + (size_t)texel[k] * (size_t)C;
  t[0] = u.x;
  t[1] = u.y;
  t[2] = u.z;
  if (C == 4) t[3] = 1.0f;
}

// One round of a padding plan: padded texels first .. first + n, each the mean of its sources
// over the first P of C channels (renorm: a normal map, whose sum is normalized instead).
__kernel void pad_round(__global const uint* texel, __global const uint* begin,
                        __global const uint* source, __global float* m, const int first,
                        const int n, const int C, const int P, const int renorm) {
  const int j = (int)get_global_id(0);
  if (j >= n) return;
  const int k = first + j;
  const uint b = begin[k], e = begin[k + 1];
  float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (uint s = b; s < e; ++s) {
    __global const float* from = m + (size_t)source[s] * (size_t)C;
    for (int c = 0; c < P; ++c) sum[c] += from[c];
  }
  float scale = 1.0f / (float)(e - b);
  if (renorm) {
    const float s2 = sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2];
    scale = s2 > 0.0f ? 1.0f / sqrt(s2) : 0.0f;
  }
  __global float* to = m + (size_t)texel[k] * (size_t)C;
  for (int c = 0; c < P; ++c) to[c] = sum[c] * scale;
}

// Own texel k: the bilinear sample of the atlas map at its four taps ((x0, y0), (x1, y0),
// (x0, y1), (x1, y1)) with fractions (fx, fy); C channels in both maps.
__kernel void resample_taps(__global const uint* texel, __global const uint* tap,
                            __global const float* fraction, __global const float* atlas,
                            __global float* out, const int n, const int C) {
  const int k = (int)get_global_id(0);
  if (k >= n) return;
  const float fx = fraction[2 * k], fy = fraction[2 * k + 1];
  __global const float* a = atlas + (size_t)tap[4 * k] * (size_t)C;
  __global const float* b = atlas + (size_t)tap[4 * k + 1] * (size_t)C;
  __global const float* c = atlas + (size_t)tap[4 * k + 2] * (size_t)C;
  __global const float* d = atlas + (size_t)tap[4 * k + 3] * (size_t)C;
  __global float* t = out + (size_t)texel[k] * (size_t)C;
  for (int i = 0; i < C; ++i)
    t[i] = (1.0f - fy) * ((1.0f - fx) * a[i] + fx * b[i]) + fy * ((1.0f - fx) * c[i] + fx * d[i]);
}

// Texel i of two 4-channel maps: where `to`'s support is at most 0.999 (the atlas does not wholly
// cover it), `from`'s texel.
__kernel void take_where_uncovered(__global float* to, __global const float* from, const int n) {
  const int i = (int)get_global_id(0);
  if (i >= n) return;
  if (!(to[4 * i + 3] > 0.999f)) vstore4(vload4(i, from), i, to);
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
  float3 t = (float3)(0.0f), nn = (float3)(0.0f);
  float sign = 0.0f;
  for (int c = 0; c < 3; ++c) {
    const float w = weight[3 * k + c];
    const float4 tg = vload4(3 * tri + c, tangents);
    t += w * tg.xyz;
    nn += w * vload3(corner_normal[3 * tri + c], unit_normals);
    sign += w * tg.w;
  }
  const float3 b = (sign < 0.0f ? -1.0f : 1.0f) * cross(nn, t);
  const size_t at = (size_t)texel[k];
  const float3 target = vload3(0, object + at * (size_t)C_in);
  // M = (t b n) as columns; its inverse's rows are cross(b, n), cross(n, t), cross(t, b) / det.
  const float3 r0 = cross(b, nn), r1 = cross(nn, t), r2 = cross(t, b);
  const float det = dot(t, r0);
  float3 ts = (float3)(0.0f, 0.0f, 1.0f);
  if (fabs(det) > 1e-12f) ts = (float3)(dot(r0, target), dot(r1, target), dot(r2, target)) / det;
  const float l = sqrt(dot(ts, ts));
  if (!isfinite(l) || l == 0.0f)
    ts = (float3)(0.0f, 0.0f, 1.0f);
  else
    ts /= l;
  if (y_down) ts.y = -ts.y;
  vstore4((float4)(ts, 1.0f), at, out);
}
