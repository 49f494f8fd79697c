#include "patch_parameterize.hpp"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Surface_mesh_parameterization/Barycentric_mapping_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "cgal_surface_mesh.hpp"
#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {

using namespace cgal;
namespace SMP = CGAL::Surface_mesh_parameterization;

// CGAL ships square and circle borders only; ours puts every border vertex where the traced
// template edges put it (arc length along each edge of the convex atlas polygon).
struct PolygonBorderParameterizer {
  const std::vector<Kernel::Point_2>* border_uv;  // by local vertex index

  template <typename VertexUVMap, typename VertexIndexMap, typename VertexParameterizedMap>
  SMP::Error_code parameterize(const SurfaceMesh& mesh, HalfedgeDescriptor bhd, VertexUVMap uvmap,
                               VertexIndexMap, VertexParameterizedMap vpmap) {
    for (VertexDescriptor v : CGAL::vertices_around_face(bhd, mesh)) {
      put(uvmap, v, (*border_uv)[std::size_t(v.idx())]);
      put(vpmap, v, true);
    }
    return SMP::OK;
  }
  bool is_border_convex() const { return true; }
};

void measure(const Mesh& mesh, const Tri& tri, const std::vector<Vec2>& uv, double dust,
             PatchReport& r, double& area3, double& area2, double& l2sum) {
  const Vec3 &q1 = mesh.positions[tri[0]], &q2 = mesh.positions[tri[1]],
             &q3 = mesh.positions[tri[2]];
  const Vec2 &p1 = uv[tri[0]], &p2 = uv[tri[1]], &p3 = uv[tri[2]];
  const double a = ((p2[0] - p1[0]) * (p3[1] - p1[1]) - (p3[0] - p1[0]) * (p2[1] - p1[1])) / 2;
  const double a3 = length(cross(q2 - q1, q3 - q1)) / 2;
  ++r.triangles;
  // The cut leaves needles and dust (intersections next to a vertex or to each other): they
  // cover next to nothing and their orientation is rounding. Folded means a triangle of some
  // size and width whose image is reversed or flat.
  const double longest2 =
      std::max({dot(q2 - q1, q2 - q1), dot(q3 - q1, q3 - q1), dot(q3 - q2, q3 - q2)});
  if (a3 <= 1e-4 * longest2 || longest2 < dust) return;
  if (!(a > 0)) {
    ++r.flipped;
    return;
  }
  // Three points of one traced path (a kink the cut left) lie on the straight atlas edge: the
  // triangle keeps its orientation but covers no atlas area. Counted apart, kept out of the
  // stretch (which it would make infinite).
  const double uv_longest2 =
      std::max({(p2[0] - p1[0]) * (p2[0] - p1[0]) + (p2[1] - p1[1]) * (p2[1] - p1[1]),
                (p3[0] - p1[0]) * (p3[0] - p1[0]) + (p3[1] - p1[1]) * (p3[1] - p1[1]),
                (p3[0] - p2[0]) * (p3[0] - p2[0]) + (p3[1] - p2[1]) * (p3[1] - p2[1])});
  if (a <= 1e-6 * uv_longest2) {
    ++r.collapsed;
    return;
  }
  // Sander et al. 2001: the Jacobian's columns Ss, St and their singular values.
  const Vec3 Ss =
      (1 / (2 * a)) * (((p2[1] - p3[1]) * q1) + ((p3[1] - p1[1]) * q2) + ((p1[1] - p2[1]) * q3));
  const Vec3 St =
      (1 / (2 * a)) * (((p3[0] - p2[0]) * q1) + ((p1[0] - p3[0]) * q2) + ((p2[0] - p1[0]) * q3));
  const double A = dot(Ss, Ss), B = dot(Ss, St), C = dot(St, St);
  const double root = std::sqrt((A - C) * (A - C) + 4 * B * B);
  const double big = std::sqrt(std::max(0.0, (A + C + root) / 2)),
               small = std::sqrt(std::max(0.0, (A + C - root) / 2));
  if (small > 0) r.max_anisotropy = std::max(r.max_anisotropy, big / small);
  area3 += a3;
  area2 += a;
  l2sum += a3 * (A + C) / 2;
}

// Squared edge length below which a triangle is dust: a ten-thousandth of the mean edge.
double dust_of(const Mesh& mesh, const std::vector<std::uint32_t>& triangles) {
  double sum = 0;
  for (std::uint32_t t : triangles)
    for (int k = 0; k < 3; ++k)
      sum += length(mesh.positions[mesh.triangles[t][std::size_t(k)]] -
                    mesh.positions[mesh.triangles[t][std::size_t((k + 1) % 3)]]);
  const double mean = triangles.empty() ? 0 : sum / (3.0 * double(triangles.size()));
  return (1e-4 * mean) * (1e-4 * mean);
}

void finish(PatchReport& r, double area3, double area2, double l2sum) {
  // Normalized by the patch's overall scale, so that 1 means no stretch beyond a uniform one.
  r.l2_stretch = area3 > 0 ? std::sqrt(l2sum / area3) * std::sqrt(area2 / area3) : 1;
}

// The report of `triangles` as they lie in the atlas now.
PatchReport measure_all(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                        const std::vector<Vec2>& atlas_uv) {
  PatchReport r;
  double area3 = 0, area2 = 0, l2 = 0;
  const double dust = dust_of(mesh, triangles);
  for (std::uint32_t t : triangles)
    measure(mesh, mesh.triangles[t], atlas_uv, dust, r, area3, area2, l2);
  finish(r, area3, area2, l2);
  return r;
}

// One edge-connected piece of a patch: a disk whose border vertices lie on its template edges.
PatchReport parameterize_piece(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                               std::vector<Vec2>& atlas_uv, std::vector<std::uint8_t>& in_atlas,
                               const std::string& what) {
  SurfaceMesh sm;
  std::unordered_map<std::uint32_t, VertexDescriptor> local;
  std::vector<std::uint32_t> global;
  const auto vertex = [&](std::uint32_t v) {
    const auto it = local.find(v);
    if (it != local.end()) return it->second;
    const Vec3& p = mesh.positions[v];
    const VertexDescriptor d = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
    local.emplace(v, d);
    global.push_back(v);
    return d;
  };
  for (std::uint32_t t : triangles) {
    const Tri& tri = mesh.triangles[t];
    const VertexDescriptor a = vertex(tri[0]), b = vertex(tri[1]), c = vertex(tri[2]);
    if (sm.add_face(a, b, c) == SurfaceMesh::null_face())
      throw InputError("mesh::correspond(): " + what +
                       " is not a manifold piece of surface (triangle " + std::to_string(t) +
                       " cannot be joined); expected a clean face mesh");
  }
  std::vector<HalfedgeDescriptor> borders;
  CGAL::Polygon_mesh_processing::extract_boundary_cycles(sm, std::back_inserter(borders));
  const long euler =
      long(sm.number_of_vertices()) - long(sm.number_of_edges()) + long(sm.number_of_faces());
  if (borders.size() != 1 || euler != 1)
    throw InputError("mesh::correspond(): " + what + " is not a disk on the surface (" +
                     std::to_string(borders.size()) + " borders, Euler characteristic " +
                     std::to_string(euler) +
                     "); expected one border (a hole in the mesh inside a patch, or paths around "
                     "the wrong side)");
  // A vertex on the border twice (two umbrellas touching) would leave CGAL an unindexed vertex.
  std::vector<int> border_in(sm.number_of_vertices(), 0);
  for (HalfedgeDescriptor h : sm.halfedges())
    if (sm.is_border(h) && ++border_in[std::size_t(sm.target(h).idx())] > 1)
      throw InputError("mesh::correspond(): " + what +
                       " touches itself at a vertex; expected a disk (a template edge traced "
                       "through the mesh twice)");
  std::vector<Kernel::Point_2> border_uv(global.size(), Kernel::Point_2(0, 0));
  std::vector<std::uint8_t> border_vertex(global.size(), 0);
  for (VertexDescriptor v : CGAL::vertices_around_face(borders[0], sm)) {
    const std::uint32_t g = global[std::size_t(v.idx())];
    if (!in_atlas[g])
      throw InputError("mesh::correspond(): " + what +
                       " has a border vertex that is on none of its template edges; "
                       "its paths do not enclose it");
    border_uv[std::size_t(v.idx())] = Kernel::Point_2(atlas_uv[g][0], atlas_uv[g][1]);
    border_vertex[std::size_t(v.idx())] = 1;
  }
  auto uvmap = sm.add_property_map<VertexDescriptor, Kernel::Point_2>("v:uv").first;
  const auto solve = [&](auto parameterizer) {
    const SMP::Error_code status = SMP::parameterize(sm, parameterizer, borders[0], uvmap);
    if (status != SMP::OK)
      throw InputError("mesh::correspond(): " + what +
                       " could not be parameterized: " + SMP::get_error_message(status));
    for (VertexDescriptor v : sm.vertices()) {
      const std::uint32_t g = global[std::size_t(v.idx())];
      if (border_vertex[std::size_t(v.idx())])
        continue;  // border vertices keep their path UVs exactly
      atlas_uv[g] = {uvmap[v].x(), uvmap[v].y()};
      in_atlas[g] = 1;
    }
    return measure_all(mesh, triangles, atlas_uv);
  };
  // Mean value coordinates follow the surface's shape best; their weights are positive, so the
  // map is one-to-one in exact arithmetic, but a needle left by the cut makes them so uneven
  // that rounding can fold a triangle. Such a patch is solved again with Tutte's uniform
  // weights, which keep every triangle unfolded.
  PatchReport r =
      solve(SMP::Mean_value_coordinates_parameterizer_3<SurfaceMesh, PolygonBorderParameterizer,
                                                        DirectSolver>(
          PolygonBorderParameterizer{&border_uv}));
  if (r.flipped > 0) {
    r = solve(SMP::Barycentric_mapping_parameterizer_3<SurfaceMesh, PolygonBorderParameterizer,
                                                       DirectSolver>(
        PolygonBorderParameterizer{&border_uv}));
    r.uniform_weights = true;
  }
  return r;
}

}  // namespace

PatchReport parameterize_patch(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                               std::vector<Vec2>& atlas_uv, std::vector<std::uint8_t>& in_atlas,
                               const std::string& what) {
  // A template edge traced exactly through a mesh vertex (a symmetric face's midline) can leave
  // a patch as two disks that touch at that vertex. One solve over both would see a vertex with
  // two umbrellas, which CGAL's parameterization cannot index; each piece is a disk bounded by
  // its template edges and is solved on its own.
  std::unordered_map<std::uint64_t, std::uint32_t> edge_owner;
  std::vector<std::uint32_t> parent(triangles.size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto root = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::uint32_t i = 0; i < triangles.size(); ++i) {
    const Tri& tri = mesh.triangles[triangles[i]];
    for (int k = 0; k < 3; ++k) {
      const auto [a, b] = std::minmax(tri[std::size_t(k)], tri[std::size_t((k + 1) % 3)]);
      const auto [it, fresh] = edge_owner.emplace((std::uint64_t(a) << 32) | b, i);
      if (!fresh) parent[root(i)] = root(it->second);
    }
  }
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> pieces;
  for (std::uint32_t i = 0; i < triangles.size(); ++i) pieces[root(i)].push_back(triangles[i]);
  if (pieces.size() == 1) return parameterize_piece(mesh, triangles, atlas_uv, in_atlas, what);
  std::vector<std::vector<std::uint32_t>> ordered;
  for (auto& [r, piece] : pieces) ordered.push_back(std::move(piece));
  std::sort(ordered.begin(), ordered.end());  // a stable order, whatever the hash
  bool uniform = false;
  for (const auto& piece : ordered)
    uniform = parameterize_piece(mesh, piece, atlas_uv, in_atlas, what).uniform_weights || uniform;
  PatchReport r = measure_all(mesh, triangles, atlas_uv);
  r.uniform_weights = uniform;
  return r;
}

std::vector<PatchReport> measure_patches(const Mesh& mesh, const std::vector<int>& triangle_patch,
                                         const std::vector<Vec2>& atlas_uv,
                                         std::size_t patch_count) {
  std::vector<PatchReport> out(patch_count);
  std::vector<double> area3(patch_count, 0), area2(patch_count, 0), l2(patch_count, 0);
  std::vector<std::uint32_t> all(mesh.triangles.size());
  for (std::uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  const double dust = dust_of(mesh, all);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int p = triangle_patch[t];
    if (p < 0 || std::size_t(p) >= patch_count) continue;
    measure(mesh, mesh.triangles[t], atlas_uv, dust, out[std::size_t(p)], area3[std::size_t(p)],
            area2[std::size_t(p)], l2[std::size_t(p)]);
  }
  for (std::size_t p = 0; p < patch_count; ++p) finish(out[p], area3[p], area2[p], l2[p]);
  return out;
}

}  // namespace furrow::mesh
