#include "atlas_taps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "texel_raster.hpp"

namespace furrow::mesh::raster {
namespace {

double uv_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

}  // namespace

Taps bilinear_taps(double u, double v, int width, int height) {
  const double x = std::clamp(u * width - 0.5, 0.0, double(width - 1));
  const double y = std::clamp((1.0 - v) * height - 0.5, 0.0, double(height - 1));
  const int x0 = int(x), y0 = int(y), x1 = std::min(x0 + 1, width - 1),
            y1 = std::min(y0 + 1, height - 1);
  const auto at = [width](int xx, int yy) {
    return std::uint32_t(std::size_t(yy) * std::size_t(width) + std::size_t(xx));
  };
  Taps t;
  t.tap = {at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1)};
  t.fx = x - x0;
  t.fy = y - y0;
  return t;
}

AtlasSurface::AtlasSurface(const Correspondence& c, int width, int height)
    : m_c(c),
      m_width(width),
      m_height(height),
      m_own(std::size_t(width) * std::size_t(height),
            {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN()}) {
  const Mesh& m = c.mesh;
  for_bands(height, 0, [&](int y0, int y1) {
    for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
      if (c.triangle_patch[ti] < 0) continue;
      const Tri& tri = m.triangles[ti];
      std::array<Vec2, 3> px, own;
      for (std::size_t k = 0; k < 3; ++k) {
        const Vec2& a = c.atlas_uv[tri[k]];
        px[k] = {a[0] * width, (1.0 - a[1]) * height};  // to_texel, for a map of any shape
        own[k] = m.uvs[m.triangle_uvs[ti][k]];
      }
      rasterize(px, width, y0, y1, [&](int x, int y, const std::array<double, 3>& l) {
        m_own[std::size_t(y) * std::size_t(width) + std::size_t(x)] = {
            float(l[0] * own[0][0] + l[1] * own[1][0] + l[2] * own[2][0]),
            float(l[0] * own[0][1] + l[1] * own[1][1] + l[2] * own[2][1])};
      });
    }
  });
}

double AtlasSurface::reach(std::size_t triangle) const {
  const Mesh& m = m_c.mesh;
  const Tri& tri = m.triangles[triangle];
  const auto& tuv = m.triangle_uvs[triangle];
  const double atlas = uv_area(m_c.atlas_uv[tri[0]], m_c.atlas_uv[tri[1]], m_c.atlas_uv[tri[2]]);
  const double own = uv_area(m.uvs[tuv[0]], m.uvs[tuv[1]], m.uvs[tuv[2]]);
  if (!(atlas > 1e-30)) return std::numeric_limits<double>::infinity();
  const double diagonal =
      std::sqrt(1.0 / (double(m_width) * m_width) + 1.0 / (double(m_height) * m_height));
  return 3.0 * diagonal * std::sqrt(own / atlas);
}

void AtlasSurface::keep_near(Taps& t, const Vec2& own_uv, double reach) const {
  if (!std::isfinite(reach)) return;
  // far[j]: tap j is covered and shows another place of the face.
  std::array<bool, 4> far{};
  bool any_far = false, any_near = false;
  for (std::size_t j = 0; j < 4; ++j) {
    const auto& o = m_own[t.tap[j]];
    if (std::isnan(o[0])) continue;  // uncovered: its support says so
    const double du = double(o[0]) - own_uv[0], dv = double(o[1]) - own_uv[1];
    far[j] = !(du * du + dv * dv <= reach * reach);
    any_far = any_far || far[j];
    any_near = any_near || !far[j];
  }
  if (!any_far || !any_near) return;
  const std::array<std::uint32_t, 4> was = t.tap;
  for (std::size_t j = 0; j < 4; ++j) {
    if (!far[j]) continue;
    // Neighbours in the 2 x 2 sample: j ^ 1 shares its row, j ^ 2 its column, j ^ 3 neither.
    // A near tap may be uncovered; taking it keeps the sample's support honest.
    for (std::size_t n : {j ^ 1u, j ^ 2u, j ^ 3u})
      if (!far[n]) {
        t.tap[j] = was[n];
        break;
      }
  }
}

}  // namespace furrow::mesh::raster
