// PLY through CGAL's polygon-soup reader, OFF through furrow's own (off_reader.hpp says why):
// positions and polygons, and a PLY's per-vertex texture coordinates; other per-vertex extras
// such as colours are ignored.
#include <CGAL/IO/PLY.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh/IO/PLY.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "mesh_triangulate.hpp"
#include "off_reader.hpp"
#include "ply_header.hpp"
#include "vertex_weld.hpp"

namespace furrow::mesh {

namespace {

using Point = CGAL::Simple_cartesian<double>::Point_3;

// The names of a PLY's vertex properties, from its header (checked already).
std::vector<std::string> ply_vertex_properties(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> names;
  bool in_vertex = false;
  for (std::string line; std::getline(in, line) && line.rfind("end_header", 0) != 0;) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "element") {
      std::string element;
      words >> element;
      in_vertex = element == "vertex" || element == "vertices";
    } else if (word == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      if (type != "list") names.push_back(name);
    }
  }
  return names;
}

// Per-vertex texture coordinates under the names exporters give them, which CGAL's
// polygon-soup reader does not take: read again through its Surface_mesh reader, which keeps
// every vertex property as a map ("v:s", ...). Empty where the file has none (or the maps do not
// match the `vertices` the soup has).
std::vector<Vec2> ply_vertex_uvs(const std::string& path, std::size_t vertices) {
  const auto names = ply_vertex_properties(path);
  const auto has = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  std::optional<std::pair<std::string, std::string>> uv;
  for (const auto& [u, v] : std::array<std::pair<const char*, const char*>, 4>{
           {{"s", "t"}, {"u", "v"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}}})
    if (!uv && has(u) && has(v)) uv = std::make_pair(std::string(u), std::string(v));
  if (!uv) return {};
  using SurfaceMesh = CGAL::Surface_mesh<Point>;
  using Vertex = SurfaceMesh::Vertex_index;
  SurfaceMesh sm;
  std::ifstream in(path, std::ios::binary);
  std::string comments;
  try {
    // Its faces may fail where the soup's do not (it wants a manifold): its vertices, read
    // first, are what is taken.
    CGAL::IO::read_PLY(in, sm, comments);
  } catch (const std::exception&) {
    return {};
  }
  if (sm.number_of_vertices() != vertices) return {};
  std::vector<Vec2> out(vertices);
  const auto take = [&](auto tag) {
    using T = decltype(tag);
    const auto [mu, found_u] = sm.property_map<Vertex, T>("v:" + uv->first);
    const auto [mv, found_v] = sm.property_map<Vertex, T>("v:" + uv->second);
    if (!found_u || !found_v) return false;
    for (std::size_t i = 0; i < vertices; ++i) {
      const Vertex vi(static_cast<SurfaceMesh::size_type>(i));
      out[i] = {double(get(mu, vi)), double(get(mv, vi))};
    }
    return true;
  };
  if (take(float{}) || take(double{})) return out;
  return {};
}

}  // namespace

Mesh read_ply_or_off(const std::string& path, MeshFormat format) {
  map::require_input_file("mesh::read_ply_or_off()", path);
  // Our own look at a PLY header first: CGAL's reader crashes on some, and reserves memory for
  // any count they declare.
  if (format == MeshFormat::ply) detail::check_ply_header(path);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (format == MeshFormat::off) {
    detail::PolygonSoup soup = detail::read_off_soup(path);
    for (const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
    polygons = std::move(soup.polygons);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("mesh::read_ply_or_off(): cannot open '" + path + "'");
  const char* kind = format == MeshFormat::ply ? "PLY" : "OFF";
  bool ok = format == MeshFormat::off;
  try {
    if (format == MeshFormat::ply) ok = CGAL::IO::read_PLY(in, points, polygons);
  } catch (const std::exception& e) {
    throw InputError("mesh::read_ply_or_off(): '" + path + "' is not a readable " + kind +
                     " file: " + e.what());
  }
  if (!ok) {
    // Where the reader stopped is the nearest thing to a line that CGAL reports.
    in.clear();
    const auto at = std::streamoff(in.tellg());
    throw InputError("mesh::read_ply_or_off(): '" + path + "' is not a readable " + kind +
                     " file (the reader stopped near byte " + std::to_string(at < 0 ? 0 : at) +
                     " after " + std::to_string(points.size()) + " vertices and " +
                     std::to_string(polygons.size()) + " faces)");
  }
  Mesh mesh;
  mesh.positions.reserve(points.size());
  for (const Point& p : points) mesh.positions.push_back({p.x(), p.y(), p.z()});
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    std::vector<Vec3> ring;
    for (std::size_t i : polygons[f]) {
      if (i >= points.size())
        throw InputError("mesh::read_ply_or_off(): '" + path + "': face " + std::to_string(f) +
                         " uses vertex " + std::to_string(i) + ", expected < " +
                         std::to_string(points.size()));
      ring.push_back(mesh.positions[i]);
    }
    for (const auto& t : triangulate_polygon(ring)) {
      mesh.triangles.push_back({std::uint32_t(polygons[f][t[0]]), std::uint32_t(polygons[f][t[1]]),
                                std::uint32_t(polygons[f][t[2]])});
      mesh.triangle_polygon.push_back(std::uint32_t(f));
    }
  }
  if (format == MeshFormat::ply) {
    std::vector<Vec2> uvs = ply_vertex_uvs(path, mesh.positions.size());
    if (!uvs.empty()) {
      mesh.uvs = std::move(uvs);
      mesh.triangle_uvs = mesh.triangles;  // per vertex: the corners' UVs are their vertices'
      // Per-vertex UVs split the vertices at every seam, as glTF's do (vertex_weld.hpp).
      detail::weld_split_vertices(mesh);
    }
  }
  return mesh;
}

}  // namespace furrow::mesh
