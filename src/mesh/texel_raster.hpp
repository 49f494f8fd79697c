// Rasterizing triangles into square maps in UV space, shared by the bakers (bake.cpp,
// tangent_space_map.cpp): texel centres, barycentrics, row bands on host threads, padding.
// Internal to the mesh layer.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "furrow/mesh/udim.hpp"

namespace furrow::mesh::raster {

// One triangle in texel space with the attributes it carries.
// Texel (x, y) centre in UV: u = (x + 0.5) / size, v = 1 - (y + 0.5) / size (OBJ's v runs up,
// rows run down).
inline Vec2 to_texel(const Vec2& uv, int size) {
  return {uv[0] * size, (1.0 - uv[1]) * size};
}

// The texel position of own UV `uv` in the map of UDIM tile `tile` (mesh/udim.hpp): UVs of
// other tiles fall outside the map and are not drawn.
inline Vec2 to_tile_texel(const Vec2& uv, int tile, int size) {
  const Vec2 o = udim_origin(tile);
  return to_texel({uv[0] - o[0], uv[1] - o[1]}, size);
}

// Calls fn(x, y, barycentric) for every texel centre inside the triangle (edges included).
template <class Fn>
void rasterize(const std::array<Vec2, 3>& p, int size, int y0, int y1, Fn&& fn) {
  const double den =
      (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
  if (std::abs(den) < 1e-18) return;
  const double minx = std::min({p[0][0], p[1][0], p[2][0]}),
               maxx = std::max({p[0][0], p[1][0], p[2][0]});
  const double miny = std::min({p[0][1], p[1][1], p[2][1]}),
               maxy = std::max({p[0][1], p[1][1], p[2][1]});
  const int xa = std::max(0, int(std::floor(minx - 0.5))),
            xb = std::min(size - 1, int(std::ceil(maxx - 0.5)));
  const int ya = std::max(y0, int(std::floor(miny - 0.5))),
            yb = std::min(y1 - 1, int(std::ceil(maxy - 0.5)));
  const double eps = -1e-9;
  for (int y = ya; y <= yb; ++y)
    for (int x = xa; x <= xb; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double l1 =
          ((px - p[0][0]) * (p[2][1] - p[0][1]) - (py - p[0][1]) * (p[2][0] - p[0][0])) / den;
      const double l2 =
          ((p[1][0] - p[0][0]) * (py - p[0][1]) - (p[1][1] - p[0][1]) * (px - p[0][0])) / den;
      const double l0 = 1 - l1 - l2;
      if (l0 < eps || l1 < eps || l2 < eps) continue;
      fn(x, y, std::array<double, 3>{l0, l1, l2});
    }
}

// Rows split into bands, one per thread; each thread rasterizes the triangles over its band.
inline void for_bands(int size, int threads, const std::function<void(int, int)>& band) {
  const int n = std::max(1, threads > 0 ? threads : int(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i) {
    const int y0 = size * i / n, y1 = size * (i + 1) / n;
    pool.emplace_back([&, y0, y1] { band(y0, y1); });
  }
  for (auto& t : pool) t.join();
}

// The padding of `rounds` texels outward from the covered texels as a plan (mesh::PadPlan):
// round by round, every empty texel next to covered ones, with those covered neighbours as its
// sources (in a fixed order); a round's texels count as covered only after the round, so that a
// round grows by one texel everywhere.
inline PadPlan plan_padding(std::vector<std::uint8_t> covered, int size, int rounds) {
  PadPlan plan;
  std::vector<std::size_t> fill;
  for (int r = 0; r < rounds; ++r) {
    plan.round.push_back(std::uint32_t(plan.texel.size()));
    fill.clear();
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(size) + std::size_t(x);
        if (covered[i]) continue;
        bool next_to = false;
        for (int dy = -1; dy <= 1 && !next_to; ++dy)
          for (int dx = -1; dx <= 1 && !next_to; ++dx) {
            const int xx = x + dx, yy = y + dy;
            next_to = xx >= 0 && yy >= 0 && xx < size && yy < size &&
                      covered[std::size_t(yy) * std::size_t(size) + std::size_t(xx)];
          }
        if (next_to) fill.push_back(i);
      }
    for (std::size_t i : fill) {
      const int x = int(i % std::size_t(size)), y = int(i / std::size_t(size));
      plan.texel.push_back(std::uint32_t(i));
      plan.begin.push_back(std::uint32_t(plan.source.size()));
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
          const std::size_t j = std::size_t(yy) * std::size_t(size) + std::size_t(xx);
          if (covered[j]) plan.source.push_back(std::uint32_t(j));
        }
    }
    for (std::size_t i : fill) covered[i] = 1;
  }
  plan.begin.push_back(std::uint32_t(plan.source.size()));
  plan.round.push_back(std::uint32_t(plan.texel.size()));
  return plan;
}

// A padding plan on one map: each padded texel takes its sources' mean (`renorm`: a normal map,
// whose first three channels' sum is normalized instead, so that a gutter texel is a unit
// normal as a renderer's filtering expects; the channels after them, such as an alpha, still
// take the mean).
inline void apply_padding(const PadPlan& plan, map::Map& m, bool renorm) {
  const int channels = m.channels();
  std::vector<double> sum(static_cast<std::size_t>(channels));
  for (std::size_t k = 0; k < plan.texel.size(); ++k) {
    std::fill(sum.begin(), sum.end(), 0.0);
    const std::uint32_t b = plan.begin[k], e = plan.begin[k + 1];
    for (std::uint32_t s = b; s < e; ++s)
      for (int c = 0; c < channels; ++c)
        sum[std::size_t(c)] += m.get(std::size_t(plan.source[s]) * channels + std::size_t(c));
    const double mean = 1.0 / double(e - b);
    double scale = mean;
    if (renorm) {
      double s2 = 0;
      for (int c = 0; c < 3; ++c) s2 += sum[std::size_t(c)] * sum[std::size_t(c)];
      scale = s2 > 0 ? 1.0 / std::sqrt(s2) : 0.0;
    }
    for (int c = 0; c < channels; ++c)
      m.set(std::size_t(plan.texel[k]) * channels + std::size_t(c),
            float(sum[std::size_t(c)] * (c < 3 ? scale : mean)));
  }
}

// Grows every map outward from the covered texels by `rounds` texels: an empty texel next to
// covered ones takes their mean (`renorm`'s normals renormalized), so that filtering near the
// border reads surface values.
inline void pad(std::vector<map::Map*> maps, std::vector<std::uint8_t> covered, int size,
                int rounds, const map::Map* renorm) {
  const PadPlan plan = plan_padding(std::move(covered), size, rounds);
  for (map::Map* m : maps) apply_padding(plan, *m, m == renorm);
}

inline float bilinear(const map::Map& m, double u, double v, int c) {
  const double x = std::clamp(u * m.width() - 0.5, 0.0, double(m.width() - 1));
  const double y = std::clamp((1.0 - v) * m.height() - 0.5, 0.0, double(m.height() - 1));
  const int x0 = int(x), y0 = int(y), x1 = std::min(x0 + 1, m.width() - 1),
            y1 = std::min(y0 + 1, m.height() - 1);
  const double fx = x - x0, fy = y - y0;
  return float((1 - fy) * ((1 - fx) * m.get(x0, y0, c) + fx * m.get(x1, y0, c)) +
               fy * ((1 - fx) * m.get(x0, y1, c) + fx * m.get(x1, y1, c)));
}

}  // namespace furrow::mesh::raster
