#include "template_overlay.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Mesh edges and template segments cross: with exact predicates and rounded constructions
// (the tag CGAL pairs with this kernel), intersections are computed and rounded to doubles.
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using CDTPlus = CGAL::Constrained_triangulation_plus_2<CDT>;

constexpr std::int64_t k_new = -1;

// Which triangle of the disk map holds a point: a uniform grid over the disk.
class DomainLocator {
 public:
  DomainLocator(const DiskMap& d, int grid)
      : m_d(d), m_grid(grid), m_cells(std::size_t(grid) * std::size_t(grid)) {
    for (std::uint32_t t = 0; t < d.closed.triangles.size(); ++t) {
      double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
      for (auto v : d.closed.triangles[t])
        for (int a = 0; a < 2; ++a)
          lo[a] = std::min(lo[a], d.uv[v][std::size_t(a)]),
          hi[a] = std::max(hi[a], d.uv[v][std::size_t(a)]);
      for (int y = cell(lo[1]); y <= cell(hi[1]); ++y)
        for (int x = cell(lo[0]); x <= cell(hi[0]); ++x)
          m_cells[std::size_t(y * m_grid + x)].push_back(t);
    }
  }
  // The triangle with p inside or nearest inside, and p's barycentric coordinates there.
  std::uint32_t locate(const Vec2& p, std::array<double, 3>& bary) const {
    double best = -std::numeric_limits<double>::infinity();
    std::uint32_t found = 0;
    const auto consider = [&](std::uint32_t t) {
      const auto b = coords(t, p);
      const double worst = std::min({b[0], b[1], b[2]});
      if (worst > best) best = worst, found = t, bary = b;
    };
    // The point's cell, then rings of cells around it: a point just off the disk (a landmark
    // on the region's border, rounding) lies in a cell no triangle reaches.
    const int cx = cell(p[0]), cy = cell(p[1]);
    for (int ring = 0; ring < m_grid && best == -std::numeric_limits<double>::infinity(); ++ring)
      for (int y = std::max(0, cy - ring); y <= std::min(m_grid - 1, cy + ring); ++y)
        for (int x = std::max(0, cx - ring); x <= std::min(m_grid - 1, cx + ring); ++x)
          if (std::max(std::abs(x - cx), std::abs(y - cy)) == ring)
            for (std::uint32_t t : m_cells[std::size_t(y * m_grid + x)]) consider(t);
    if (best == -std::numeric_limits<double>::infinity())
      throw InternalError("mesh::overlay_template(): a point of the domain lies in no triangle");
    return found;
  }
  std::array<double, 3> coords(std::uint32_t t, const Vec2& p) const {
    const Tri& x = m_d.closed.triangles[t];
    const Vec2 &a = m_d.uv[x[0]], &b = m_d.uv[x[1]], &c = m_d.uv[x[2]];
    const double den = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if (std::abs(den) < 1e-300) return {-1e9, -1e9, -1e9};
    const double l1 = ((p[0] - a[0]) * (c[1] - a[1]) - (p[1] - a[1]) * (c[0] - a[0])) / den;
    const double l2 = ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / den;
    return {1 - l1 - l2, l1, l2};
  }

 private:
  int cell(double x) const {
    return std::clamp(int(std::floor((x + 1.0) * 0.5 * m_grid)), 0, m_grid - 1);
  }
  const DiskMap& m_d;
  int m_grid;
  std::vector<std::vector<std::uint32_t>> m_cells;
};

}  // namespace

Overlay overlay_template(const DiskMap& disk, const FaceTemplate& t,
                         const std::vector<Vec2>& landmarks, const std::string& what) {
  CDTPlus cdt;
  std::vector<CDTPlus::Vertex_handle> vh(disk.closed.positions.size());
  // Which disk-map vertex a triangulation vertex is (vertices made by intersections have none;
  // their info is not initialized by CGAL, so it is not used).
  std::map<CDTPlus::Vertex_handle, std::int64_t> original;
  for (std::size_t v = 0; v < vh.size(); ++v) {
    vh[v] = cdt.insert(K::Point_2(disk.uv[v][0], disk.uv[v][1]));
    original.emplace(vh[v], std::int64_t(v));
  }
  const auto source_of = [&](CDTPlus::Vertex_handle h) {
    const auto it = original.find(h);
    return it == original.end() ? k_new : it->second;
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> seen;
  for (const Tri& x : disk.closed.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = x[std::size_t(k)], b = x[std::size_t((k + 1) % 3)];
      if (seen.emplace(std::minmax(a, b), true).second && vh[a] != vh[b])
        cdt.insert_constraint(vh[a], vh[b]);
    }
  std::vector<CDTPlus::Vertex_handle> lh;
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    lh.push_back(cdt.insert(K::Point_2(landmarks[i][0], landmarks[i][1])));
  }
  for (std::size_t i = 0; i < lh.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (lh[i] == lh[j])
        throw InputError("mesh::correspond(): " + what + ": landmarks '" + t.vertices[i].name +
                         "' and '" + t.vertices[j].name +
                         "' fall on the same point of the surface; expected distinct landmarks");
  const auto edges = t.edges();
  std::vector<CDTPlus::Constraint_id> cids;
  for (const auto& e : edges)
    cids.push_back(cdt.insert_constraint(lh[std::size_t(e[0])], lh[std::size_t(e[1])]));

  // Number the vertices; new ones (intersections, landmarks) get their place on the surface
  // from the disk-map triangle that holds them.
  const DomainLocator locator(disk, 256);
  Overlay o;
  std::map<CDTPlus::Vertex_handle, std::uint32_t> index;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    const Vec2 p{v->point().x(), v->point().y()};
    index[v] = std::uint32_t(o.domain.size());
    o.domain.push_back(p);
    const std::int64_t src = source_of(v);
    o.source.push_back(src);
    if (src >= 0) {
      o.mesh.positions.push_back(disk.closed.positions[std::size_t(src)]);
      o.weights.push_back({{std::uint32_t(src), 1.0}});
    } else {
      std::array<double, 3> b{1, 0, 0};
      const Tri& x = disk.closed.triangles[locator.locate(p, b)];
      for (double& c : b) c = std::max(c, 0.0);
      const double s = b[0] + b[1] + b[2];
      o.mesh.positions.push_back((b[0] / s) * disk.closed.positions[x[0]] +
                                 (b[1] / s) * disk.closed.positions[x[1]] +
                                 (b[2] / s) * disk.closed.positions[x[2]]);
      o.weights.push_back({{x[0], b[0] / s}, {x[1], b[1] / s}, {x[2], b[2] / s}});
    }
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const Tri tri{index.at(f->vertex(0)), index.at(f->vertex(1)), index.at(f->vertex(2))};
    const Vec2 c{(o.domain[tri[0]][0] + o.domain[tri[1]][0] + o.domain[tri[2]][0]) / 3,
                 (o.domain[tri[0]][1] + o.domain[tri[1]][1] + o.domain[tri[2]][1]) / 3};
    std::array<double, 3> b{1, 0, 0};
    const std::uint32_t parent = locator.locate(c, b);
    // A free-border domain is not convex: the triangulation's faces in its concavities lie on
    // no surface.
    if (std::min({b[0], b[1], b[2]}) < -1e-7) continue;
    o.parent.push_back(parent);
    o.mesh.triangles.push_back(tri);
  }
  for (std::size_t i = 0; i < edges.size(); ++i) {
    std::vector<std::uint32_t> path;
    for (auto it = cdt.vertices_in_constraint_begin(cids[i]);
         it != cdt.vertices_in_constraint_end(cids[i]); ++it)
      path.push_back(index.at(*it));
    if (path.front() != index.at(lh[std::size_t(edges[i][0])]))
      std::reverse(path.begin(), path.end());
    o.paths.push_back(std::move(path));
  }
  for (const auto& h : lh) o.landmark_vertex.push_back(index.at(h));
  return o;
}

}  // namespace furrow::mesh
