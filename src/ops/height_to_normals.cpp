#include "furrow/ops/height_to_normals.hpp"

#include <algorithm>
#include <cmath>

namespace furrow::ops {

map::Map height_to_normals(const map::Map& height, float strength) {
  const int w = height.width(), h = height.height();
  map::Map out(w, h, 3);
  float* o = out.f32();
  auto slope = [&](int x0, int y0, int x1, int y1, int span) {
    return span > 0 ? (height.get(x1, y1, 0) - height.get(x0, y0, 0)) / float(span) : 0.0f;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int xa = std::max(x - 1, 0), xb = std::min(x + 1, w - 1);
      const int ya = std::max(y - 1, 0), yb = std::min(y + 1, h - 1);
      const float dx = slope(xa, y, xb, y, xb - xa);
      const float dy = slope(x, ya, x, yb, yb - ya);
      // In double: a strength of 1e20 squared would overflow float, and the normal be 0.
      const double nx = -double(strength) * dx, ny = -double(strength) * dy;
      const double inv = 1.0 / std::sqrt(nx * nx + ny * ny + 1.0);
      float* p = o + 3 * (std::size_t(y) * std::size_t(w) + std::size_t(x));
      p[0] = float(nx * inv);
      p[1] = float(ny * inv);
      p[2] = float(inv);
    }
  return out;
}

}  // namespace furrow::ops
