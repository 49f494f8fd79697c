#include "disk_parameterize.hpp"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Surface_mesh_parameterization/Circular_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Two_vertices_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <CGAL/Eigen_solver_traits.h>
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "cgal_surface_mesh.hpp"
#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {
using namespace cgal;
namespace SMP = CGAL::Surface_mesh_parameterization;
}  // namespace

DiskMap parameterize_disk(const Mesh& region, const std::string& what) {
  DiskMap d;
  d.closed = region;
  d.region_vertices = region.positions.size();
  d.region_triangles = region.triangles.size();
  SurfaceMesh sm;
  for (const Vec3& p : region.positions) sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
  for (std::size_t t = 0; t < region.triangles.size(); ++t) {
    const Tri& x = region.triangles[t];
    if (sm.add_face(VertexDescriptor(x[0]), VertexDescriptor(x[1]), VertexDescriptor(x[2])) ==
        SurfaceMesh::null_face())
      throw InputError(
          "mesh::correspond(): " + what +
          ": the face region is not a manifold surface (input triangle " +
          std::to_string(region.triangle_polygon.empty() ? t : region.triangle_polygon[t]) +
          " cannot be joined to its neighbours); expected a clean, consistently wound mesh");
  }
  std::vector<HalfedgeDescriptor> borders;
  CGAL::Polygon_mesh_processing::extract_boundary_cycles(sm, std::back_inserter(borders));
  if (borders.empty())
    throw InputError("mesh::correspond(): " + what +
                     ": the face region has no border (a closed surface); expected "
                     "an open face region");
  const auto cycle_length = [&](HalfedgeDescriptor h) {
    double l = 0;
    for (HalfedgeDescriptor x : CGAL::halfedges_around_face(h, sm))
      l += std::sqrt(CGAL::squared_distance(sm.point(sm.source(x)), sm.point(sm.target(x))));
    return l;
  };
  std::size_t outer = 0;
  for (std::size_t i = 1; i < borders.size(); ++i)
    if (cycle_length(borders[i]) > cycle_length(borders[outer])) outer = i;
  for (std::size_t i = 0; i < borders.size(); ++i) {
    if (i == outer) continue;
    std::vector<VertexDescriptor> loop;
    Vec3 c{0, 0, 0};
    for (HalfedgeDescriptor x : CGAL::halfedges_around_face(borders[i], sm)) {
      loop.push_back(sm.source(x));
      c = c + d.closed.positions[std::size_t(sm.source(x).idx())];
    }
    c = (1.0 / double(loop.size())) * c;
    const VertexDescriptor centre = sm.add_vertex(Kernel::Point_3(c[0], c[1], c[2]));
    d.closed.positions.push_back(c);
    d.fill_loops.emplace_back();
    for (const VertexDescriptor v : loop) d.fill_loops.back().push_back(std::uint32_t(v.idx()));
    // A border halfedge a->b has no face yet: the fan's triangles take them.
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const VertexDescriptor a = loop[k], b = loop[(k + 1) % loop.size()];
      if (sm.add_face(a, b, centre) == SurfaceMesh::null_face())
        throw InputError("mesh::correspond(): " + what +
                         ": a hole of the face region cannot be closed");
      d.closed.triangles.push_back(
          {std::uint32_t(a.idx()), std::uint32_t(b.idx()), std::uint32_t(centre.idx())});
    }
  }
  const long euler =
      long(sm.number_of_vertices()) - long(sm.number_of_edges()) + long(sm.number_of_faces());
  if (euler != 1)
    throw InputError("mesh::correspond(): " + what +
                     ": the face region is not a disk once its holes are closed "
                     "(Euler characteristic " +
                     std::to_string(euler) + ", expected 1: one piece, no handles)");
  borders.clear();
  CGAL::Polygon_mesh_processing::extract_boundary_cycles(sm, std::back_inserter(borders));
  const HalfedgeDescriptor bhd = borders.front();  // the one border left: the outer one
  auto uvmap = sm.add_property_map<VertexDescriptor, Kernel::Point_2>("v:uv").first;
  d.uv.resize(d.closed.positions.size());
  const auto take = [&] {
    for (VertexDescriptor v : sm.vertices())
      d.uv[std::size_t(v.idx())] = {uvmap[v].x(), uvmap[v].y()};
    // One-to-one: every triangle turns the same way.
    std::size_t positive = 0, negative = 0;
    for (const Tri& t : d.closed.triangles) {
      const Vec2 &a = d.uv[t[0]], &b = d.uv[t[1]], &c = d.uv[t[2]];
      const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      (area > 0 ? positive : negative)++;
    }
    return positive == 0 || negative == 0;
  };
  // Least squares conformal maps (a free border) keep the surface's shapes, so that straight
  // segments in the domain are nearly straight on the face; they can fold a deep pocket,
  // where the mean value map onto a circle (one-to-one by Tutte's theorem) takes over.
  // Factored by CHOLMOD's supernodal Cholesky (its own AMD / METIS ordering, dense blocks
  // through BLAS): a 1M-vertex face flattens in 31 s, where Eigen's simplicial LDL^T, going
  // column by column, took 81 s with METIS's ordering and 195 s with AMD. The system is the
  // normal equations of the least squares conformal energy, symmetric positive definite.
  using SupernodalSolver = CGAL::Eigen_solver_traits<Eigen::CholmodSupernodalLLT<
      CGAL::Eigen_sparse_symmetric_matrix<double>::EigenType, Eigen::Lower>>;
  using Conformal =
      SMP::LSCM_parameterizer_3<SurfaceMesh, SMP::Two_vertices_parameterizer_3<SurfaceMesh>,
                                SupernodalSolver>;
  if (SMP::parameterize(sm, Conformal(), bhd, uvmap) == SMP::OK && take()) {
    // Scaled into [-1, 1]^2, which the overlay's grid covers.
    Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
    for (const Vec2& p : d.uv)
      for (int a = 0; a < 2; ++a)
        lo[std::size_t(a)] = std::min(lo[std::size_t(a)], p[std::size_t(a)]),
        hi[std::size_t(a)] = std::max(hi[std::size_t(a)], p[std::size_t(a)]);
    const double half = 0.5 * std::max(hi[0] - lo[0], hi[1] - lo[1]);
    for (Vec2& p : d.uv)
      p = {(p[0] - 0.5 * (lo[0] + hi[0])) / half * 0.99,
           (p[1] - 0.5 * (lo[1] + hi[1])) / half * 0.99};
    d.conformal = true;
    return d;
  }
  using Parameterizer = SMP::Mean_value_coordinates_parameterizer_3<
      SurfaceMesh, SMP::Circular_border_arc_length_parameterizer_3<SurfaceMesh>, DirectSolver>;
  const SMP::Error_code status = SMP::parameterize(sm, Parameterizer(), bhd, uvmap);
  if (status != SMP::OK)
    throw InputError("mesh::correspond(): " + what +
                     ": the face region could not be laid flat: " + SMP::get_error_message(status));
  take();
  return d;
}

}  // namespace furrow::mesh
