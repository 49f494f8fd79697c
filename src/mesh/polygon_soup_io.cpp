// PLY through CGAL's polygon-soup reader, OFF through furrow's own (off_reader.hpp says why):
// positions and polygons; per-vertex extras such as colours are ignored.
#include <CGAL/IO/PLY.h>
#include <CGAL/Simple_cartesian.h>

#include <fstream>

#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "mesh_triangulate.hpp"
#include "off_reader.hpp"
#include "ply_header.hpp"

namespace furrow::mesh {

Mesh read_ply_or_off(const std::string& path, MeshFormat format) {
  map::require_input_file("mesh::read_ply_or_off()", path);
  // Our own look at a PLY header first: CGAL's reader crashes on some, and reserves memory for
  // any count they declare.
  if (format == MeshFormat::ply) detail::check_ply_header(path);
  using Point = CGAL::Simple_cartesian<double>::Point_3;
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
  return mesh;
}

}  // namespace furrow::mesh
