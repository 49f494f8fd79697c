// Tiny hand-built meshes and templates for the mesh tests: a plane grid, a sphere cap with its
// analytic normals, a quad strip, and a 3 x 3 template over the plane.
#pragma once

#include <cmath>
#include <string>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/mesh.hpp"

namespace furrow::test {

// An n x n grid of quads (two triangles each) over [-1, 1]^2 at z = 0, facing +z, with UVs
// u = (x + 1) / 2, v = (y + 1) / 2.
inline mesh::Mesh plane_grid(int n) {
  mesh::Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1.0 + 2.0 * i / n, y = -1.0 + 2.0 * j / n;
      m.positions.push_back({x, y, 0.0});
      m.uvs.push_back({(x + 1) / 2, (y + 1) / 2});
    }
  const auto at = [n](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  m.triangle_uvs = m.triangles;
  return m;
}

// The plane grid bent onto a sphere of `radius` around `centre` = (0, 0, 1 - radius): grid
// point (x, y) goes to the direction (tan(x/2), tan(y/2), 1), so the cap faces +z and spans
// about 57 degrees. Its true normal at p is normalize(p - centre).
inline mesh::Mesh sphere_cap(int n, double radius, mesh::Vec3& centre) {
  mesh::Mesh m = plane_grid(n);
  centre = {0, 0, 1 - radius};
  for (auto& p : m.positions) {
    const mesh::Vec3 d = mesh::normalized({std::tan(p[0] * 0.5), std::tan(p[1] * 0.5), 1.0});
    p = mesh::operator+(centre, mesh::operator*(radius, d));
  }
  return m;
}

// A 3 x 3 template over [-0.8, 0.8]^2 (9 vertices, 8 triangles), atlas uv = (x + 1) / 2; the
// centre patch pair is masked ("nose"), the rest split between "forehead" and "cheek".
inline mesh::FaceTemplate grid_template() {
  mesh::FaceTemplate t;
  t.name = "grid9";
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      mesh::TemplateVertex v;
      v.name = "g" + std::to_string(j) + std::to_string(i);
      const double x = -0.8 + 0.8 * i, y = -0.8 + 0.8 * j;
      v.uv = {(x + 1) / 2, (y + 1) / 2};
      t.vertices.push_back(v);
    }
  const auto at = [](int i, int j) { return j * 3 + i; };
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const std::string region = j == 1 ? "forehead" : "cheek";
      const bool masked = i == 0 && j == 0;
      t.patches.push_back({{at(i, j), at(i + 1, j), at(i + 1, j + 1)}, region, masked});
      t.patches.push_back({{at(i, j), at(i + 1, j + 1), at(i, j + 1)}, region, masked});
    }
  return t;
}

}  // namespace furrow::test
