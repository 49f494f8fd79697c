#include "furrow/mesh/smooth.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/smooth_shape.h>
#include <CGAL/Surface_mesh.h>

#include "furrow/error.hpp"

namespace furrow::mesh {

std::vector<Vec3> smooth_shape(const Mesh& m, double time, int iterations,
                               const std::string& what) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SM = CGAL::Surface_mesh<K::Point_3>;
  namespace PMP = CGAL::Polygon_mesh_processing;
  if (!(time > 0) || iterations < 1)
    throw InputError("mesh::smooth_shape(): time " + std::to_string(time) + " and iterations " +
                     std::to_string(iterations) + ", expected time > 0 and iterations >= 1");
  SM sm;
  std::vector<SM::Vertex_index> vi;
  vi.reserve(m.positions.size());
  for (const Vec3& p : m.positions) vi.push_back(sm.add_vertex(K::Point_3(p[0], p[1], p[2])));
  std::size_t skipped = 0;
  for (const Tri& t : m.triangles)
    if (sm.add_face(vi[t[0]], vi[t[1]], vi[t[2]]) == SM::null_face()) ++skipped;
  if (skipped > m.triangles.size() / 100)
    throw InputError("mesh::smooth_shape(): " + what + ": " + std::to_string(skipped) +
                     " triangles are not manifold (an edge in more than two triangles, or "
                     "flipped against a neighbour); expected a manifold surface");
  auto constrained = sm.add_property_map<SM::Vertex_index, bool>("v:constrained", false).first;
  for (auto v : sm.vertices())
    if (sm.is_border(v) || sm.is_isolated(v)) constrained[v] = true;
  PMP::smooth_shape(sm, time,
                    CGAL::parameters::number_of_iterations(unsigned(iterations))
                        .vertex_is_constrained_map(constrained));
  std::vector<Vec3> out(m.positions.size());
  for (std::size_t i = 0; i < vi.size(); ++i) {
    const auto& p = sm.point(vi[i]);
    out[i] = {p.x(), p.y(), p.z()};
  }
  return out;
}

}  // namespace furrow::mesh
