#include "furrow/mesh/mikktspace.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "furrow/error.hpp"

namespace furrow::mesh {
namespace {

struct TriangleFrame {
  Vec3 os{0, 0, 0};  // unit tangent along dP/du (zero if degenerate)
  bool orientation_preserving = false;
  bool degenerate = true;
};

Vec3 project_unit(const Vec3& v, const Vec3& n) {
  const Vec3 p = v - dot(n, v) * n;
  const double l = length(p);
  return l > 0 ? (1.0 / l) * p : Vec3{0, 0, 0};
}

}  // namespace

std::vector<Tangent> mikktspace_tangents(const Mesh& m) {
  if (!m.has_uvs() || !m.has_normals())
    throw InputError("mesh::mikktspace_tangents(): the mesh needs UVs and normals for tangents");
  const std::size_t T = m.triangles.size();
  const auto P = [&](std::size_t t, int c) { return m.positions[m.triangles[t][std::size_t(c)]]; };
  const auto UV = [&](std::size_t t, int c) { return m.uvs[m.triangle_uvs[t][std::size_t(c)]]; };
  const auto N = [&](std::size_t t, int c) {
    return normalized(m.normals[m.triangle_normals[t][std::size_t(c)]]);
  };

  // 1. Per triangle (mikktspace.c InitTriInfo).
  std::vector<TriangleFrame> frames(T);
  for (std::size_t t = 0; t < T; ++t) {
    const Vec3 d1 = P(t, 1) - P(t, 0), d2 = P(t, 2) - P(t, 0);
    const Vec2 a = UV(t, 0), b = UV(t, 1), c = UV(t, 2);
    const double t21x = b[0] - a[0], t21y = b[1] - a[1], t31x = c[0] - a[0], t31y = c[1] - a[1];
    const double area2 = t21x * t31y - t21y * t31x;
    const Vec3 os = t31y * d1 - t21y * d2;
    auto& f = frames[t];
    f.orientation_preserving = area2 > 0;
    const double len = length(os);
    if (std::abs(area2) > 1e-30 && len > 0) {
      f.os = ((f.orientation_preserving ? 1.0 : -1.0) / len) * os;
      f.degenerate = false;
    }
  }

  // 2. Welded vertices (vertex, UV, normal) and the corners at each.
  using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>;
  std::map<Key, std::uint32_t> weld;
  std::vector<std::uint32_t> corner_weld(3 * T);
  for (std::size_t t = 0; t < T; ++t)
    for (int c = 0; c < 3; ++c) {
      const Key k{m.triangles[t][std::size_t(c)], m.triangle_uvs[t][std::size_t(c)],
                  m.triangle_normals[t][std::size_t(c)]};
      const auto it = weld.emplace(k, std::uint32_t(weld.size())).first;
      corner_weld[3 * t + std::size_t(c)] = it->second;
    }
  std::vector<std::vector<std::uint32_t>> corners_at(weld.size());  // corner ids 3t + c
  for (std::size_t i = 0; i < corner_weld.size(); ++i)
    corners_at[corner_weld[i]].push_back(std::uint32_t(i));

  std::vector<Tangent> out(3 * T, Tangent{0, 0, 0, 1});
  std::vector<std::uint8_t> done(3 * T, 0);
  for (std::size_t w = 0; w < corners_at.size(); ++w) {
    const auto& corners = corners_at[w];
    // Groups: the triangles at w joined through a shared edge (w, x) when both have the same
    // orientation (mikktspace.c Build4RuleGroups / AssignRecur). Union-find over the corners.
    std::vector<std::size_t> parent(corners.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    const auto find = [&](std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < corners.size(); ++i)
      for (std::size_t j = i + 1; j < corners.size(); ++j) {
        const std::size_t ti = corners[i] / 3, tj = corners[j] / 3;
        if (frames[ti].orientation_preserving != frames[tj].orientation_preserving &&
            !frames[ti].degenerate && !frames[tj].degenerate)
          continue;
        // Do they share another welded vertex (an edge through w)?
        bool shared = false;
        for (int a = 0; a < 3 && !shared; ++a) {
          const auto wa = corner_weld[3 * ti + std::size_t(a)];
          if (wa == w) continue;
          for (int b = 0; b < 3; ++b)
            if (corner_weld[3 * tj + std::size_t(b)] == wa) shared = true;
        }
        if (shared) parent[find(i)] = find(j);
      }
    std::map<std::size_t, std::vector<std::uint32_t>> groups;
    for (std::size_t i = 0; i < corners.size(); ++i) groups[find(i)].push_back(corners[i]);
    for (const auto& [root, group] : groups) {
      // 3. Angle-weighted sum of the projected triangle tangents (mikktspace.c EvalTspace).
      const std::size_t t0 = group[0] / 3;
      const Vec3 n = N(t0, int(group[0] % 3));
      Vec3 sum{0, 0, 0};
      bool preserving = frames[t0].orientation_preserving;
      bool any = false;
      for (std::uint32_t corner : group) {
        const std::size_t t = corner / 3;
        const int c = int(corner % 3);
        if (frames[t].degenerate) continue;
        if (!any) preserving = frames[t].orientation_preserving;
        any = true;
        const Vec3 os = project_unit(frames[t].os, n);
        const Vec3 e1 = project_unit(P(t, (c + 2) % 3) - P(t, c), n);
        const Vec3 e2 = project_unit(P(t, (c + 1) % 3) - P(t, c), n);
        const double angle = std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
        sum = sum + angle * os;
      }
      if (!any || !(length(sum) > 0)) continue;  // left to the degenerate pass below
      const Vec3 tangent = normalized(sum);
      for (std::uint32_t corner : group) {
        out[corner] = {tangent[0], tangent[1], tangent[2], preserving ? 1.0 : -1.0};
        done[corner] = 1;
      }
    }
  }
  // Degenerate corners: another corner's tangent at the same vertex, else any perpendicular.
  std::vector<int> by_vertex(m.positions.size(), -1);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (done[i]) by_vertex[m.triangles[i / 3][i % 3]] = int(i);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (done[i]) continue;
    const Vec3 n = N(i / 3, int(i % 3));
    const int other = by_vertex[m.triangles[i / 3][i % 3]];
    Vec3 t = other >= 0 ? Vec3{out[std::size_t(other)][0], out[std::size_t(other)][1],
                               out[std::size_t(other)][2]}
                        : Vec3{1, 0, 0};
    t = project_unit(t, n);
    if (!(length(t) > 0)) t = project_unit(Vec3{0, 1, 0}, n);
    out[i] = {t[0], t[1], t[2], other >= 0 ? out[std::size_t(other)][3] : 1.0};
  }
  return out;
}

}  // namespace furrow::mesh
