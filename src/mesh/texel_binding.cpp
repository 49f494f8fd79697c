#include "furrow/mesh/texel_binding.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "atlas_taps.hpp"
#include "furrow/error.hpp"
#include "texel_raster.hpp"

namespace furrow::mesh {
namespace {

constexpr std::uint32_t k_none = std::numeric_limits<std::uint32_t>::max();

using raster::apply_padding;
using raster::plan_padding;

// Triangles drawn in order into a size x size map, as mesh::bake draws them (row bands on host
// threads, a later triangle winning a texel): per texel the last triangle and its weights.
TexelBinding bind_triangles(const std::vector<std::array<Vec2, 3>>& px,
                            const std::vector<Tri>& corners, const std::vector<std::uint32_t>& ids,
                            int size, int padding) {
  if (size < 1 || size > 32768)
    throw InputError("mesh::bind_texels(): size " + std::to_string(size) + ", expected 1..32768");
  const std::size_t N = std::size_t(size) * std::size_t(size);
  std::vector<std::uint32_t> last(N, k_none);
  std::vector<std::array<float, 3>> weights(N);
  raster::for_bands(size, 0, [&](int y0, int y1) {
    for (std::size_t t = 0; t < px.size(); ++t)
      raster::rasterize(px[t], size, y0, y1, [&](int x, int y, const std::array<double, 3>& l) {
        const std::size_t i = std::size_t(y) * std::size_t(size) + std::size_t(x);
        last[i] = std::uint32_t(t);
        weights[i] = {float(l[0]), float(l[1]), float(l[2])};
      });
  });
  TexelBinding b;
  b.size = size;
  b.padding = padding;
  std::vector<std::uint8_t> covered(N, 0);
  for (std::size_t i = 0; i < N; ++i) {
    if (last[i] == k_none) continue;
    covered[i] = 1;
    b.texel.push_back(std::uint32_t(i));
    b.triangle.push_back(ids[last[i]]);
    b.corner.push_back(corners[last[i]]);
    b.weight.push_back(weights[i]);
  }
  b.pad = plan_padding(std::move(covered), size, padding);
  return b;
}

std::size_t plan_bytes(const PadPlan& p) {
  return (p.texel.size() + p.begin.size() + p.source.size() + p.round.size()) *
         sizeof(std::uint32_t);
}

}  // namespace

std::size_t TexelBinding::bytes() const {
  return texel.size() * (2 * sizeof(std::uint32_t) + sizeof(corner[0]) + sizeof(weight[0])) +
         plan_bytes(pad);
}

std::size_t ResampleTable::bytes() const {
  return texel.size() * (sizeof(std::uint32_t) + sizeof(tap[0]) + sizeof(fraction[0])) +
         plan_bytes(pad);
}

TexelBinding bind_atlas(const Correspondence& c, int size, int padding) {
  const Mesh& m = c.mesh;
  std::vector<std::array<Vec2, 3>> px;
  std::vector<Tri> corners;
  std::vector<std::uint32_t> ids;
  for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
    if (c.triangle_patch[ti] < 0) continue;
    std::array<Vec2, 3> p;
    for (std::size_t k = 0; k < 3; ++k)
      p[k] = raster::to_texel(c.atlas_uv[m.triangles[ti][k]], size);
    px.push_back(p);
    corners.push_back(m.triangles[ti]);
    ids.push_back(std::uint32_t(ti));
  }
  return bind_triangles(px, corners, ids, size, padding);
}

TexelBinding bind_own_uvs(const Mesh& m, int size, int padding,
                          const std::vector<std::uint8_t>* on_top, int tile) {
  if (!m.has_uvs())
    throw InputError("mesh::bind_own_uvs(): the mesh has no UVs of its own to bind");
  std::vector<std::size_t> order(m.triangles.size());
  for (std::size_t ti = 0; ti < order.size(); ++ti) order[ti] = ti;
  if (on_top && on_top->size() == m.triangles.size())
    std::stable_partition(order.begin(), order.end(),
                          [&](std::size_t ti) { return !(*on_top)[ti]; });
  std::vector<std::array<Vec2, 3>> px;
  std::vector<Tri> corners;
  std::vector<std::uint32_t> ids;
  for (std::size_t ti : order) {
    std::array<Vec2, 3> p;
    for (std::size_t k = 0; k < 3; ++k)
      p[k] = raster::to_tile_texel(m.uvs[m.triangle_uvs[ti][k]], tile, size);
    px.push_back(p);
    corners.push_back(m.triangles[ti]);
    ids.push_back(std::uint32_t(ti));
  }
  return bind_triangles(px, corners, ids, size, padding);
}

map::Map gather_normals(const TexelBinding& b, const std::vector<Vec3>& normals) {
  map::Map out(b.size, b.size, 3);
  float* o = out.f32();
  const int n = int(b.texel.size());
  raster::for_bands(n, 0, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      const auto& c = b.corner[std::size_t(k)];
      const auto& l = b.weight[std::size_t(k)];
      const Vec3 v = normalized(double(l[0]) * normals[c[0]] + double(l[1]) * normals[c[1]] +
                                double(l[2]) * normals[c[2]]);
      float* t = o + 3 * std::size_t(b.texel[std::size_t(k)]);
      for (std::size_t i = 0; i < 3; ++i) t[i] = float(v[i]);
    }
  });
  apply_padding(b.pad, out, true);
  return out;
}

map::Map gather_field(const TexelBinding& b, const std::vector<float>& field) {
  map::Map out(b.size, b.size, 1);
  float* o = out.f32();
  for (std::size_t k = 0; k < b.texel.size(); ++k) {
    const auto& c = b.corner[k];
    const auto& l = b.weight[k];
    o[b.texel[k]] =
        float(double(l[0]) * field[c[0]] + double(l[1]) * field[c[1]] + double(l[2]) * field[c[2]]);
  }
  apply_padding(b.pad, out, false);
  return out;
}

map::Map coverage(const TexelBinding& b) {
  map::Map out(b.size, b.size, 1);
  for (std::uint32_t i : b.texel) out.set(i, 1.0f);
  return out;
}

namespace {

ResampleTable bind_resample_tile(const raster::AtlasSurface& surface, int size, int padding,
                                 int tile) {
  const std::size_t N = std::size_t(size) * std::size_t(size);
  std::vector<raster::Taps> taps(N);
  std::vector<std::uint8_t> covered(N, 0);
  raster::for_own_texel_taps(surface, size, tile, [&](int x, int y, const raster::Taps& t) {
    const std::size_t i = std::size_t(y) * std::size_t(size) + std::size_t(x);
    taps[i] = t;
    covered[i] = 1;
  });
  ResampleTable t;
  t.size = size;
  t.atlas_width = surface.width();
  t.atlas_height = surface.height();
  for (std::size_t i = 0; i < N; ++i) {
    if (!covered[i]) continue;
    t.texel.push_back(std::uint32_t(i));
    t.tap.push_back(taps[i].tap);
    t.fraction.push_back({float(taps[i].fx), float(taps[i].fy)});
  }
  t.pad = plan_padding(std::move(covered), size, padding);
  return t;
}

}  // namespace

std::vector<ResampleTable> bind_resample(const Correspondence& c, const std::vector<int>& tiles,
                                         int size, int atlas_width, int atlas_height, int padding) {
  if (!c.mesh.has_uvs())
    throw InputError("mesh::bind_resample(): the face has no UVs of its own to resample into");
  if (size < 1 || size > 32768 || atlas_width < 1 || atlas_height < 1)
    throw InputError("mesh::bind_resample(): size " + std::to_string(size) + ", expected 1..32768");
  // One drawing of the atlas for every tile: the surface does not depend on the tile.
  const raster::AtlasSurface surface(c, atlas_width, atlas_height);
  std::vector<ResampleTable> out;
  for (int tile : tiles) out.push_back(bind_resample_tile(surface, size, padding, tile));
  return out;
}

ResampleTable bind_resample(const Correspondence& c, int size, int atlas_width, int atlas_height,
                            int padding, int tile) {
  return std::move(
      bind_resample(c, std::vector<int>{tile}, size, atlas_width, atlas_height, padding).front());
}

map::Map resample(const ResampleTable& t, const map::Map& atlas_map) {
  if (atlas_map.width() != t.atlas_width || atlas_map.height() != t.atlas_height)
    throw InternalError("mesh::resample(): the atlas map is " + std::to_string(atlas_map.width()) +
                        " x " + std::to_string(atlas_map.height()) + ", the table was made for " +
                        std::to_string(t.atlas_width) + " x " + std::to_string(t.atlas_height));
  const int channels = atlas_map.channels();
  map::Map out(t.size, t.size, channels);
  const int n = int(t.texel.size());
  raster::for_bands(n, 0, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      const auto& tap = t.tap[std::size_t(k)];
      const double fx = t.fraction[std::size_t(k)][0], fy = t.fraction[std::size_t(k)][1];
      for (int c = 0; c < channels; ++c) {
        auto v = [&](int j) {
          return atlas_map.get(std::size_t(tap[std::size_t(j)]) * channels + c);
        };
        out.set(
            std::size_t(t.texel[std::size_t(k)]) * channels + std::size_t(c),
            float((1 - fy) * ((1 - fx) * v(0) + fx * v(1)) + fy * ((1 - fx) * v(2) + fx * v(3))));
      }
    }
  });
  apply_padding(t.pad, out, false);
  return out;
}

void rotate_own_normals(map::Map& rotation, const map::Map& own) {
  if (rotation.empty()) {  // none: a frame without details is the own normals
    rotation = own;
    return;
  }
  if (rotation.channels() != 4 || own.channels() != 4 ||
      rotation.precision() != map::Precision::f32 || own.precision() != map::Precision::f32 ||
      rotation.width() != own.width() || rotation.height() != own.height())
    throw InternalError(
        "mesh::rotate_own_normals(): two float maps of 4 channels and one size expected");
  float* to = rotation.f32();
  const float* from = own.f32();
  const std::size_t texels = rotation.texel_count();
  for (std::size_t i = 0; i < texels; ++i) {
    float* t = to + 4 * i;
    const double x = t[0], y = t[1], z = t[2], w = t[3];
    const double l2 = x * x + y * y + z * z + w * w;
    if (!(l2 > 1e-12)) {  // no rotation: where the atlas does not reach
      std::copy(from + 4 * i, from + 4 * i + 4, t);
      continue;
    }
    // v + w t + u x t, t = 2 u x v: the kernel's formula, in double.
    const double inv = 1.0 / std::sqrt(l2);
    const Vec3 u{x * inv, y * inv, z * inv};
    const Vec3 v{from[4 * i], from[4 * i + 1], from[4 * i + 2]};
    const Vec3 tv = 2.0 * cross(u, v);
    const Vec3 turned = v + (w * inv) * tv + cross(u, tv);
    for (std::size_t k = 0; k < 3; ++k) t[k] = float(turned[k]);
    t[3] = from[4 * i + 3];
  }
}

std::vector<Vec3> working_normals(const Correspondence& c, const std::vector<Vec3>& input_normals) {
  std::vector<Vec3> out(c.mesh.positions.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    Vec3 n{0, 0, 0};
    for (const auto& [iv, w] : c.vertex_weights[v]) n = n + w * input_normals[iv];
    out[v] = normalized(n);
  }
  return out;
}

}  // namespace furrow::mesh
