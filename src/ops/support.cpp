#include "furrow/ops/support.hpp"

#include <cmath>
#include <string>

#include "furrow/error.hpp"
#include "tile_io.hpp"

namespace furrow::ops {

namespace {
bool on_support(const map::Map& normals, const map::Map* support, int x, int y) {
  return support ? support->get(x, y, 0) > 0.5f : normals.valid(x, y);
}
bool bad_normal(double l2) {
  return !std::isfinite(l2) || l2 < 1e-12;
}
double length2(const map::Map& n, int x, int y) {
  const double a = n.get(x, y, 0), b = n.get(x, y, 1), c = n.get(x, y, 2);
  return a * a + b * b + c * c;
}
}  // namespace

BadNormals count_bad_normals(const map::Map& normals, const map::Map* support, int y0, int y1) {
  BadNormals bad;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < normals.width(); ++x) {
      if (!on_support(normals, support, x, y)) continue;
      const double l2 = length2(normals, x, y);
      if (!std::isfinite(l2))
        ++bad.non_finite;
      else if (bad_normal(l2))
        ++bad.zero;
    }
  return bad;
}

SupportedNormals supported_normals(const map::Map& normals, const map::Map* support) {
  if (normals.channels() < 3)
    throw InputError("ops::supported_normals(): the normal map has " +
                     std::to_string(normals.channels()) + " channel(s); expected 3 or 4 (x y z)");
  if (support && (support->width() != normals.width() || support->height() != normals.height()))
    throw InputError("ops::supported_normals(): the support mask is " +
                     std::to_string(support->width()) + "x" + std::to_string(support->height()) +
                     " but the normal map is " + std::to_string(normals.width()) + "x" +
                     std::to_string(normals.height()) + "; expected the same size");
  SupportedNormals out{map::Map(normals.width(), normals.height(), 4), 0};
  float* o = out.map.f32();
  for (int y = 0; y < normals.height(); ++y) {
    for (int x = 0; x < normals.width(); ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(normals.width()) + std::size_t(x);
      const bool on = on_support(normals, support, x, y);
      float v[3] = {normals.get(x, y, 0), normals.get(x, y, 1), normals.get(x, y, 2)};
      float m = 0.0f;
      if (on) {
        const double l2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2];
        if (bad_normal(l2)) {
          ++out.bad_count;  // a NaN, infinite or zero-length normal: masked, never propagated
        } else {
          const float inv = float(1.0 / std::sqrt(l2));
          for (float& c : v) c *= inv;
          m = 1.0f;
        }
      }
      o[4 * i + 0] = m * v[0];
      o[4 * i + 1] = m * v[1];
      o[4 * i + 2] = m * v[2];
      o[4 * i + 3] = m;
      if (m == 0.0f) o[4 * i + 0] = o[4 * i + 1] = o[4 * i + 2] = 0.0f;
    }
  }
  return out;
}

void supported_normals(TileChain& chain, const DeviceTile& in, const DeviceTile& out) {
  if (in.channels != 4 || out.channels != 4 || !(in.rect == out.rect))
    throw InternalError(
        "ops::supported_normals(): on a chain, a 4-channel tile (n, support) into one of its "
        "rect");
  detail::elementwise(chain, "supported_from_w", {&in}, out);
}

}  // namespace furrow::ops
