#include "mesh_triangulate.hpp"

#include <algorithm>
#include <cmath>

namespace furrow::mesh {

namespace {
double smallest_angle_cos(const Vec3& a, const Vec3& b, const Vec3& c) {
  // The largest cosine of the three corners: the worst corner of the triangle.
  const auto corner = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    const Vec3 u = normalized(q - p), v = normalized(r - p);
    return dot(u, v);
  };
  return std::max({corner(a, b, c), corner(b, c, a), corner(c, a, b)});
}
}  // namespace

std::vector<std::array<unsigned, 3>> triangulate_polygon(const std::vector<Vec3>& ring) {
  const unsigned n = unsigned(ring.size());
  std::vector<std::array<unsigned, 3>> out;
  if (n < 3) return out;
  if (n == 3) return {{0, 1, 2}};
  if (n == 4) {
    if (length(ring[2] - ring[0]) <= length(ring[3] - ring[1])) return {{0, 1, 2}, {0, 2, 3}};
    return {{0, 1, 3}, {1, 2, 3}};
  }
  unsigned best = 0;
  double best_cos = 2;
  for (unsigned s = 0; s < n; ++s) {
    double worst = -2;
    for (unsigned k = 1; k + 1 < n; ++k)
      worst =
          std::max(worst, smallest_angle_cos(ring[s], ring[(s + k) % n], ring[(s + k + 1) % n]));
    if (worst < best_cos) best_cos = worst, best = s;
  }
  for (unsigned k = 1; k + 1 < n; ++k) out.push_back({best, (best + k) % n, (best + k + 1) % n});
  return out;
}

}  // namespace furrow::mesh
