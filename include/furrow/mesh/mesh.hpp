// A face mesh as the host side works on it: triangles over shared vertices, with optional
// per-corner UVs and normals (so UV seams and hard edges survive), and the source polygon of
// every triangle (quads and polygons are triangulated on reading).
//
// Units are the file's own (ICT-FaceKit and the Lee Perry-Smith OBJ are in centimetres);
// reports in millimetres take a `unit_mm` factor from the caller.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace furrow::mesh {

using Vec3 = std::array<double, 3>;
using Vec2 = std::array<double, 2>;
using Tri = std::array<std::uint32_t, 3>;

struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;  // counter-clockwise seen from outside

  // Per-corner attributes: corner c of triangle t uses uvs[triangle_uvs[t][c]]. Empty when the
  // file has none; a UV seam is a vertex whose corners use different UV indices.
  std::vector<Vec2> uvs;
  std::vector<Tri> triangle_uvs;
  std::vector<Vec3> normals;
  std::vector<Tri> triangle_normals;

  // The polygon of the file each triangle came from (for writing quads back and for reports).
  std::vector<std::uint32_t> triangle_polygon;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
  bool has_uvs() const { return !triangle_uvs.empty(); }
  bool has_normals() const { return !triangle_normals.empty(); }
};

// Throws InputError naming `what` (usually the file) when indices are out of range or the
// attribute arrays disagree in length.
void validate(const Mesh& mesh, const std::string& what);

// Area-weighted vertex normals (unit; zero for isolated vertices).
std::vector<Vec3> vertex_normals(const Mesh& mesh);

// Per-vertex UVs when every vertex has exactly one UV (no seams); empty otherwise.
std::vector<Vec2> vertex_uvs_without_seams(const Mesh& mesh);

// The connected piece of every vertex (a label shared by the vertices of one piece), joining
// through the triangles, or only those with `use[t]` set when `use` is given.
std::vector<std::uint32_t> connected_pieces(const Mesh& mesh,
                                            const std::vector<std::uint8_t>* use = nullptr);

// Quads and polygons split by their shape on reading, so two faces of one topology (a neutral
// and its blendshape) can differ in their triangles. Gives `mesh` the triangles of `like` when
// both come from the same polygons (the same vertices per source polygon); false otherwise.
bool adopt_triangulation(Mesh& mesh, const Mesh& like);

// The mean edge length, for scale-aware defaults.
double mean_edge_length(const Mesh& mesh);

// Small vector helpers shared by the mesh code.
inline Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
inline Vec3 operator*(double s, const Vec3& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double length(const Vec3& a);
Vec3 normalized(const Vec3& a);
// The point of segment ab nearest p.
Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);

}  // namespace furrow::mesh
