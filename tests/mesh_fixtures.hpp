// Tiny hand-built meshes and templates for the mesh tests: a plane grid, a sphere cap with its
// analytic normals, a quad strip, and a 3 x 3 template over the plane.
#pragma once

#include <cmath>
#include <cstdint>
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

// A binary glTF with one triangle (positions, normals, UVs, 16-bit indices), built by hand so
// that the test needs no writer; `extra` goes into the JSON's top level.
inline std::string tiny_glb(const std::string& extra = "",
                            const std::string& nodes = R"([{"mesh":0,"translation":[0,0,5]}])") {
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const float nrm[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float uv[6] = {0, 1, 1, 1, 0, 0};
  const std::uint16_t idx[4] = {0, 1, 2, 0};  // padded to 4 bytes
  std::string bin;
  bin.append(reinterpret_cast<const char*>(pos), sizeof pos);
  bin.append(reinterpret_cast<const char*>(nrm), sizeof nrm);
  bin.append(reinterpret_cast<const char*>(uv), sizeof uv);
  bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  std::string json =
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":)" + nodes +
      ","
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},"indices":3}]}],)"
      R"("buffers":[{"byteLength":)" +
      std::to_string(bin.size()) +
      R"(}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36},)"
      R"({"buffer":0,"byteOffset":72,"byteLength":24},{"buffer":0,"byteOffset":96,"byteLength":6}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
      R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"},)"
      R"({"bufferView":2,"componentType":5126,"count":3,"type":"VEC2"},)"
      R"({"bufferView":3,"componentType":5123,"count":3,"type":"SCALAR"}])" +
      extra + "}";
  while (json.size() % 4) json += ' ';
  std::string out = "glTF";
  const auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(std::uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  u32(std::uint32_t(json.size()));
  out += "JSON";
  out += json;
  u32(std::uint32_t(bin.size()));
  out.append("BIN\0", 4);
  out += bin;
  return out;
}

}  // namespace furrow::test
