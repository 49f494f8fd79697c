#include "furrow/mesh/mikktspace.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <tuple>

#include "furrow/error.hpp"

namespace furrow::mesh {
namespace {

// mikktspace.c's NotZero: a float is zero when its magnitude is at most FLT_MIN.
bool not_zero(double x) {
  return std::abs(x) > double(std::numeric_limits<float>::min());
}
bool not_zero(const Vec3& v) {
  return not_zero(v[0]) || not_zero(v[1]) || not_zero(v[2]);
}

// v without its component along n, then unit length where it is not zero (the reference's
// "project" step, which does not normalize a zero vector).
Vec3 project(const Vec3& v, const Vec3& n) {
  const Vec3 p = v - dot(n, v) * n;
  return not_zero(p) ? (1.0 / length(p)) * p : p;
}

struct TriangleInfo {
  Vec3 os{0, 0, 0}, ot{0, 0, 0};  // unit first-order derivatives, signed by the orientation
  bool orientation_preserving = false;
  bool group_with_any = true;  // no UV area or no derivative: joins any group it touches
  std::array<int, 3> neighbours{-1, -1, -1};  // across edge k (corner k to corner k + 1)
  std::array<int, 3> group{-1, -1, -1};       // the group of corner k
};

struct Group {
  std::uint32_t vertex;  // the welded vertex (a corner id) the group's triangles share
  bool orientation_preserving;
  std::vector<std::uint32_t> triangles;
};

}  // namespace

std::vector<Tangent> mikktspace_tangents(const Mesh& m) {
  if (!m.has_uvs() || !m.has_normals())
    throw InputError("mesh::mikktspace_tangents(): the mesh needs UVs and normals for tangents");
  const std::size_t T = m.triangles.size();
  const auto corner_position = [&](std::size_t c) {
    return m.positions[m.triangles[c / 3][c % 3]];
  };
  const auto corner_uv = [&](std::size_t c) { return m.uvs[m.triangle_uvs[c / 3][c % 3]]; };
  const auto corner_normal = [&](std::size_t c) {
    return normalized(m.normals[m.triangle_normals[c / 3][c % 3]]);
  };

  // Corners welded by value: the same position, normal and UV (GenerateSharedVerticesIndexList),
  // so that a file writing one normal or UV per corner welds as the reference welds it. Each
  // corner's welded vertex is the first corner with its values.
  // Positions are welded first (sorted by value), then the corners at one position by their
  // normal and UV: a few per vertex, compared directly.
  std::vector<std::uint32_t> weld(3 * T);
  {
    const std::size_t V = m.positions.size();
    std::vector<std::uint32_t> order(V), position_weld(V);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return std::tie(m.positions[a], a) < std::tie(m.positions[b], b);
    });
    for (std::size_t i = 0; i < V; ++i)
      position_weld[order[i]] = i > 0 && m.positions[order[i]] == m.positions[order[i - 1]]
                                    ? position_weld[order[i - 1]]
                                    : order[i];
    // The corners of each welded position, in corner order (a counting sort).
    std::vector<std::uint32_t> start(V + 1, 0), at_position(3 * T);
    for (std::size_t c = 0; c < 3 * T; ++c) ++start[position_weld[m.triangles[c / 3][c % 3]] + 1];
    for (std::size_t v = 0; v < V; ++v) start[v + 1] += start[v];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < 3 * T; ++c)
      at_position[fill[position_weld[m.triangles[c / 3][c % 3]]]++] = std::uint32_t(c);
    // Equal indices are equal values; other indices are compared by value.
    const auto same_normal = [&](std::size_t a, std::size_t b) {
      const auto ia = m.triangle_normals[a / 3][a % 3], ib = m.triangle_normals[b / 3][b % 3];
      return ia == ib || corner_normal(a) == corner_normal(b);
    };
    const auto same_uv = [&](std::size_t a, std::size_t b) {
      const auto ia = m.triangle_uvs[a / 3][a % 3], ib = m.triangle_uvs[b / 3][b % 3];
      return ia == ib || m.uvs[ia] == m.uvs[ib];
    };
    for (std::size_t v = 0; v < V; ++v)
      for (std::uint32_t i = start[v]; i < start[v + 1]; ++i) {
        const std::uint32_t c = at_position[i];
        weld[c] = c;
        for (std::uint32_t j = start[v]; j < i; ++j) {
          const std::uint32_t e = at_position[j];
          if (weld[e] == e && same_normal(e, c) && same_uv(e, c)) {
            weld[c] = e;
            break;
          }
        }
      }
  }
  const auto P = [&](std::size_t t, int k) {
    return corner_position(weld[3 * t + std::size_t(k)]);
  };
  const auto UV = [&](std::size_t t, int k) { return corner_uv(weld[3 * t + std::size_t(k)]); };

  // Degenerate triangles: two corners at one position. They take no part until the end, where
  // each corner copies the tangent of a good triangle's corner at its welded vertex.
  std::vector<std::uint32_t> good;
  std::vector<std::uint8_t> degenerate(T, 0);
  for (std::size_t t = 0; t < T; ++t) {
    const Vec3 a = P(t, 0), b = P(t, 1), c = P(t, 2);
    degenerate[t] = a == b || a == c || b == c;
    if (!degenerate[t]) good.push_back(std::uint32_t(t));
  }

  // Per good triangle (InitTriInfo): derivatives, orientation, whether it groups with any.
  std::vector<TriangleInfo> info(T);
  for (std::uint32_t t : good) {
    const Vec3 d1 = P(t, 1) - P(t, 0), d2 = P(t, 2) - P(t, 0);
    const Vec2 a = UV(t, 0), b = UV(t, 1), c = UV(t, 2);
    const double t21x = b[0] - a[0], t21y = b[1] - a[1], t31x = c[0] - a[0], t31y = c[1] - a[1];
    const double area2 = t21x * t31y - t21y * t31x;
    const Vec3 os = t31y * d1 - t21y * d2, ot = (-t31x) * d1 + t21x * d2;
    auto& f = info[t];
    f.orientation_preserving = area2 > 0;
    if (not_zero(area2)) {
      const double len_os = length(os), len_ot = length(ot), sign = area2 > 0 ? 1.0 : -1.0;
      if (not_zero(len_os)) f.os = (sign / len_os) * os;
      if (not_zero(len_ot)) f.ot = (sign / len_ot) * ot;
      if (not_zero(len_os / std::abs(area2)) && not_zero(len_ot / std::abs(area2)))
        f.group_with_any = false;
    }
  }

  // Neighbours across edges walked in opposite directions, each edge paired once, in the
  // reference's order (edges sorted by their welded ends, then by triangle: BuildNeighborsFast).
  {
    struct Edge {
      std::uint32_t lo, hi, t;
    };
    std::vector<Edge> edges;
    edges.reserve(3 * good.size());
    for (std::uint32_t t : good)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = weld[3 * t + std::size_t(k)];
        const std::uint32_t b = weld[3 * t + std::size_t((k + 1) % 3)];
        edges.push_back({std::min(a, b), std::max(a, b), t});
      }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
      return std::tie(x.lo, x.hi, x.t) < std::tie(y.lo, y.hi, y.t);
    });
    // The edge of triangle t between welded vertices a and b: its number and its direction.
    const auto edge_of = [&](std::uint32_t t, std::uint32_t a, std::uint32_t b, int& number) {
      const auto w = [&](int k) { return weld[3 * t + std::size_t(k)]; };
      if (w(0) == a || w(0) == b) {
        if (w(1) == a || w(1) == b) {
          number = 0;
          return std::pair{w(0), w(1)};
        }
        number = 2;
        return std::pair{w(2), w(0)};
      }
      number = 1;
      return std::pair{w(1), w(2)};
    };
    for (std::size_t i = 0; i < edges.size(); ++i) {
      int ea = 0;
      const auto dir_a = edge_of(edges[i].t, edges[i].lo, edges[i].hi, ea);
      if (info[edges[i].t].neighbours[std::size_t(ea)] != -1) continue;
      for (std::size_t j = i + 1;
           j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi; ++j) {
        int eb = 0;
        const auto dir_b = edge_of(edges[j].t, edges[j].lo, edges[j].hi, eb);
        if (dir_a.first == dir_b.second && dir_a.second == dir_b.first &&
            info[edges[j].t].neighbours[std::size_t(eb)] == -1) {
          info[edges[i].t].neighbours[std::size_t(ea)] = int(edges[j].t);
          info[edges[j].t].neighbours[std::size_t(eb)] = int(edges[i].t);
          break;
        }
      }
    }
  }

  // Groups (Build4RuleGroups, AssignRecur): from each unassigned corner of a triangle that does
  // not group with any, the triangles around its welded vertex reached through the two edges
  // at it, while their orientation matches; a group-with-anything triangle takes the
  // orientation of the first group that reaches it (the reference's one order dependency).
  std::vector<Group> groups;
  const auto corner_at = [&](std::uint32_t t, std::uint32_t vertex) {
    for (int k = 0; k < 3; ++k)
      if (weld[3 * t + std::size_t(k)] == vertex) return k;
    return -1;
  };
  const std::function<bool(std::uint32_t, std::size_t)> assign = [&](std::uint32_t t,
                                                                     std::size_t g) {
    auto& f = info[t];
    const int k = corner_at(t, groups[g].vertex);
    if (k < 0) return false;
    if (f.group[std::size_t(k)] == int(g)) return true;
    if (f.group[std::size_t(k)] != -1) return false;
    if (f.group_with_any && f.group[0] == -1 && f.group[1] == -1 && f.group[2] == -1)
      f.orientation_preserving = groups[g].orientation_preserving;
    if (f.orientation_preserving != groups[g].orientation_preserving) return false;
    groups[g].triangles.push_back(t);
    f.group[std::size_t(k)] = int(g);
    const int left = f.neighbours[std::size_t(k)], right = f.neighbours[std::size_t((k + 2) % 3)];
    if (left >= 0) assign(std::uint32_t(left), g);
    if (right >= 0) assign(std::uint32_t(right), g);
    return true;
  };
  for (std::uint32_t t : good)
    for (int k = 0; k < 3; ++k) {
      auto& f = info[t];
      if (f.group_with_any || f.group[std::size_t(k)] != -1) continue;
      const std::size_t g = groups.size();
      groups.push_back({weld[3 * t + std::size_t(k)], f.orientation_preserving, {t}});
      f.group[std::size_t(k)] = int(g);
      const int left = f.neighbours[std::size_t(k)], right = f.neighbours[std::size_t((k + 2) % 3)];
      if (left >= 0) assign(std::uint32_t(left), g);
      if (right >= 0) assign(std::uint32_t(right), g);
    }

  // Tangents per group (GenerateTSpaces, EvalTspace): a corner's tangent is the angle-weighted
  // sum, over the triangles of its group whose derivatives are within the angular threshold of
  // its own (180 degrees by default: all but exactly opposite ones), of their tangents projected
  // into the vertex normal's plane. Corners no group reaches keep the reference's default,
  // (1, 0, 0) with sign -1.
  std::vector<Tangent> out(3 * T, Tangent{1, 0, 0, -1});
  // The reference's threshold in its own float arithmetic: cos of pi rounded up is -1.
  const float pi = 3.14159265358979323846f;
  const double threshold_cos = double(float(std::cos(180.0f * pi / 180.0f)));
  std::vector<Vec3> projected_os, projected_ot;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Group& group = groups[g];
    const Vec3 n = corner_normal(group.vertex);
    // The sum over a subgroup; the whole group is the usual subgroup, so it is kept apart.
    const auto tangent_of = [&](const std::vector<std::uint32_t>& members) {
      Vec3 sum{0, 0, 0};
      for (std::uint32_t t : members) {
        if (info[t].group_with_any) continue;
        const int k = corner_at(t, group.vertex);
        const Vec3 p1 = P(t, k), p0 = P(t, (k + 2) % 3), p2 = P(t, (k + 1) % 3);
        const Vec3 v1 = project(p0 - p1, n), v2 = project(p2 - p1, n);
        const double angle = std::acos(std::clamp(dot(v1, v2), -1.0, 1.0));
        sum = sum + angle * project(info[t].os, n);
      }
      return not_zero(sum) ? normalized(sum) : sum;
    };
    std::optional<Vec3> whole_group;
    std::map<std::vector<std::uint32_t>, Vec3> subgroup_tangents;
    // The group's derivatives projected once; a triangle's subgroup is those within the
    // threshold of its own.
    const std::size_t k = group.triangles.size();
    projected_os.resize(k);
    projected_ot.resize(k);
    for (std::size_t j = 0; j < k; ++j) {
      projected_os[j] = project(info[group.triangles[j]].os, n);
      projected_ot[j] = project(info[group.triangles[j]].ot, n);
    }
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t f = group.triangles[i];
      const int index = info[f].group[0] == int(g) ? 0 : info[f].group[1] == int(g) ? 1 : 2;
      members.clear();
      for (std::size_t j = 0; j < k; ++j) {
        const std::uint32_t t = group.triangles[j];
        const bool any = info[f].group_with_any || info[t].group_with_any;
        if (any || t == f ||
            (dot(projected_os[i], projected_os[j]) > threshold_cos &&
             dot(projected_ot[i], projected_ot[j]) > threshold_cos))
          members.push_back(t);
      }
      const Vec3* found = nullptr;
      if (members.size() == group.triangles.size()) {
        if (!whole_group) whole_group = tangent_of(members);
        found = &*whole_group;
      } else {
        std::sort(members.begin(), members.end());
        auto it = subgroup_tangents.find(members);
        if (it == subgroup_tangents.end())
          it = subgroup_tangents.emplace(members, tangent_of(members)).first;
        found = &it->second;
      }
      const Vec3& tangent = *found;
      out[3 * f + std::size_t(index)] = {tangent[0], tangent[1], tangent[2],
                                         group.orientation_preserving ? 1.0 : -1.0};
    }
  }

  // Degenerate triangles (DegenEpilogue): each corner copies the first good triangle's corner at
  // its welded vertex, in triangle order.
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> first_good_corner(3 * T, none);  // by welded vertex
  for (std::uint32_t t : good)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& first = first_good_corner[weld[3 * t + std::size_t(k)]];
      if (first == none) first = 3 * t + std::uint32_t(k);
    }
  for (std::size_t t = 0; t < T; ++t) {
    if (!degenerate[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t first = first_good_corner[weld[3 * t + std::size_t(k)]];
      if (first != none) out[3 * t + std::size_t(k)] = out[first];
    }
  }
  return out;
}

}  // namespace furrow::mesh
