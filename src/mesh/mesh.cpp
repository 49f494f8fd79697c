#include "furrow/mesh/mesh.hpp"

#include <algorithm>

#include <cmath>
#include <set>
#include <utility>

#include "furrow/error.hpp"

namespace furrow::mesh {

double length(const Vec3& a) {
  return std::sqrt(dot(a, a));
}

Vec3 normalized(const Vec3& a) {
  const double l = length(a);
  return l > 0 ? (1.0 / l) * a : Vec3{0, 0, 0};
}

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l = dot(d, d);
  const double f = l > 0 ? std::clamp(dot(p - a, d) / l, 0.0, 1.0) : 0.0;
  return a + f * d;
}

void validate(const Mesh& mesh, const std::string& what) {
  const auto check = [&](const std::vector<Tri>& tris, std::size_t n, const char* kind) {
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (auto i : tris[t])
        if (i >= n)
          throw InputError("mesh::validate(): " + what + ": triangle " + std::to_string(t) +
                           " uses " + kind + " " + std::to_string(i) + ", expected < " +
                           std::to_string(n));
  };
  check(mesh.triangles, mesh.positions.size(), "vertex");
  if (!mesh.triangle_uvs.empty()) {
    if (mesh.triangle_uvs.size() != mesh.triangles.size())
      throw InputError("mesh::validate(): " + what + ": UV corners for " +
                       std::to_string(mesh.triangle_uvs.size()) + " triangles, expected " +
                       std::to_string(mesh.triangles.size()));
    check(mesh.triangle_uvs, mesh.uvs.size(), "UV");
  }
  if (!mesh.triangle_normals.empty()) {
    if (mesh.triangle_normals.size() != mesh.triangles.size())
      throw InputError("mesh::validate(): " + what + ": normal corners for " +
                       std::to_string(mesh.triangle_normals.size()) + " triangles, expected " +
                       std::to_string(mesh.triangles.size()));
    check(mesh.triangle_normals, mesh.normals.size(), "normal");
  }
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    for (double c : mesh.positions[v])
      if (!std::isfinite(c))
        throw InputError("mesh::validate(): " + what + ": vertex " + std::to_string(v) +
                         " has coordinate " + number_text(c) +
                         " (a number past float's range, 3.4e38, reads as infinite), expected "
                         "finite numbers");
}

std::vector<Vec3> vertex_normals(const Mesh& mesh) {
  std::vector<Vec3> n(mesh.positions.size(), Vec3{0, 0, 0});
  for (const Tri& t : mesh.triangles) {
    // The cross product's length is twice the area: area weighting for free.
    const Vec3 f = cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                         mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (auto i : t) n[i] = n[i] + f;
  }
  for (Vec3& v : n) v = normalized(v);
  return n;
}

std::vector<Vec2> vertex_uvs_without_seams(const Mesh& mesh) {
  if (!mesh.has_uvs()) return {};
  std::vector<std::int64_t> uv_of(mesh.positions.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      std::int64_t& u = uv_of[mesh.triangles[t][c]];
      const std::uint32_t k = mesh.triangle_uvs[t][c];
      if (u >= 0 && u != k && mesh.uvs[std::size_t(u)] != mesh.uvs[k]) return {};
      u = k;
    }
  std::vector<Vec2> out(mesh.positions.size(), Vec2{0, 0});
  for (std::size_t v = 0; v < out.size(); ++v)
    if (uv_of[v] >= 0) out[v] = mesh.uvs[std::size_t(uv_of[v])];
  return out;
}

std::vector<std::uint32_t> connected_pieces(const Mesh& mesh,
                                            const std::vector<std::uint8_t>* use) {
  std::vector<std::uint32_t> parent(mesh.positions.size());
  for (std::uint32_t v = 0; v < parent.size(); ++v) parent[v] = v;
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (use && !(*use)[t]) continue;
    const Tri& tri = mesh.triangles[t];
    parent[find(tri[1])] = find(tri[0]);
    parent[find(tri[2])] = find(tri[0]);
  }
  for (std::uint32_t v = 0; v < parent.size(); ++v) parent[v] = find(v);
  return parent;
}

bool adopt_triangulation(Mesh& mesh, const Mesh& like) {
  if (mesh.positions.size() != like.positions.size() ||
      mesh.triangle_polygon.size() != like.triangle_polygon.size() ||
      mesh.triangle_polygon != like.triangle_polygon)
    return false;
  if (mesh.triangles == like.triangles) return true;
  // Same polygons: each polygon's triangles use the same vertex set on both.
  for (std::size_t t = 0; t < mesh.triangles.size();) {
    std::size_t e = t;
    std::set<std::uint32_t> a, b;
    while (e < mesh.triangles.size() && mesh.triangle_polygon[e] == mesh.triangle_polygon[t]) {
      a.insert(mesh.triangles[e].begin(), mesh.triangles[e].end());
      b.insert(like.triangles[e].begin(), like.triangles[e].end());
      ++e;
    }
    if (a != b) return false;
    t = e;
  }
  const bool corners = mesh.has_uvs() && like.has_uvs() && mesh.uvs.size() == like.uvs.size();
  mesh.triangles = like.triangles;
  if (corners)
    mesh.triangle_uvs = like.triangle_uvs;
  else
    mesh.triangle_uvs.clear(), mesh.uvs.clear();
  mesh.triangle_normals.clear();
  mesh.normals.clear();
  return true;
}

double mean_edge_length(const Mesh& mesh) {
  double sum = 0;
  std::size_t n = 0;
  for (const Tri& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      sum += length(mesh.positions[t[(c + 1) % 3]] - mesh.positions[t[c]]);
      ++n;
    }
  return n ? sum / double(n) : 0.0;
}

}  // namespace furrow::mesh
