#include "template_overlay.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {

// Per triangulation vertex: the disk-map vertex it is (-1 for one the triangulation made: an
// intersection or a landmark inside a triangle), and its number in the overlay.
struct VertexInfo {
  std::int64_t source = -1;
  std::uint32_t index = 0;
};

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Mesh edges and template segments cross: with exact predicates and rounded constructions
// (the tag CGAL pairs with this kernel), intersections are computed and rounded to doubles.
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using CDTPlus = CGAL::Constrained_triangulation_plus_2<CDT>;

// How close (in the domain, which spans [-1, 1]^2) a triangle must come to a template segment
// to be cut with it. Far above the rounding of the triangulation's intersection points (about
// 1e-16), far below a triangle's size.
constexpr double k_touch = 1e-9;

double orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// Which triangles of the disk map lie near a point: a uniform grid over the disk, each cell
// listing the triangles whose bounding boxes reach it.
class DomainGrid {
 public:
  DomainGrid(const DiskMap& d, int grid)
      : m_d(d), m_grid(grid), m_cells(std::size_t(grid) * std::size_t(grid)) {
    for (std::uint32_t t = 0; t < d.closed.triangles.size(); ++t) {
      double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
      for (auto v : d.closed.triangles[t])
        for (int a = 0; a < 2; ++a)
          lo[a] = std::min(lo[a], d.uv[v][std::size_t(a)]),
          hi[a] = std::max(hi[a], d.uv[v][std::size_t(a)]);
      for (int y = cell(lo[1] - k_touch); y <= cell(hi[1] + k_touch); ++y)
        for (int x = cell(lo[0] - k_touch); x <= cell(hi[0] + k_touch); ++x)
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
    const double den = orientation(a, b, c);
    if (std::abs(den) < 1e-300) return {-1e9, -1e9, -1e9};
    const double l1 = orientation(a, p, c) / den;
    const double l2 = orientation(a, b, p) / den;
    return {1 - l1 - l2, l1, l2};
  }
  // Calls f(t) for every triangle that comes within k_touch of the segment from p to q (some
  // more, never fewer), each once per call.
  template <typename F>
  void near_segment(const Vec2& p, const Vec2& q, std::vector<std::uint32_t>& stamp,
                    std::uint32_t mark, F&& f) const {
    // Samples every half cell along the segment: every point of it then lies in a sample's
    // cell or in one next to it.
    const double cell_size = 2.0 / m_grid;
    const double len = std::hypot(q[0] - p[0], q[1] - p[1]);
    const int steps = std::max(1, int(std::ceil(len / (0.5 * cell_size))));
    for (int s = 0; s <= steps; ++s) {
      const double w = double(s) / steps;
      const int cx = cell(p[0] + w * (q[0] - p[0])), cy = cell(p[1] + w * (q[1] - p[1]));
      for (int y = std::max(0, cy - 1); y <= std::min(m_grid - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(m_grid - 1, cx + 1); ++x)
          for (std::uint32_t t : m_cells[std::size_t(y * m_grid + x)])
            if (stamp[t] != mark) {
              stamp[t] = mark;
              if (touches(t, p, q)) f(t);
            }
    }
  }

 private:
  int cell(double x) const {
    return std::clamp(int(std::floor((x + 1.0) * 0.5 * m_grid)), 0, m_grid - 1);
  }
  // Whether the triangle and the segment come within k_touch of each other: no axis among the
  // triangle's edge normals and the segment's normal separates them by more (separating axes;
  // near corners this says yes a little too often, which costs only time).
  bool touches(std::uint32_t t, const Vec2& p, const Vec2& q) const {
    const Tri& x = m_d.closed.triangles[t];
    const Vec2* c[3] = {&m_d.uv[x[0]], &m_d.uv[x[1]], &m_d.uv[x[2]]};
    const auto separated = [&](double nx, double ny) {
      const double n = std::hypot(nx, ny);
      if (n < 1e-300) return false;
      nx /= n, ny /= n;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Vec2* v : c) {
        const double d = nx * (*v)[0] + ny * (*v)[1];
        lo = std::min(lo, d), hi = std::max(hi, d);
      }
      const double a = nx * p[0] + ny * p[1], b = nx * q[0] + ny * q[1];
      return std::min(a, b) > hi + k_touch || std::max(a, b) < lo - k_touch;
    };
    for (int k = 0; k < 3; ++k) {
      const Vec2 &a = *c[k], &b = *c[(k + 1) % 3];
      if (separated(b[1] - a[1], a[0] - b[0])) return false;
    }
    return !separated(q[1] - p[1], p[0] - q[0]);
  }

  const DiskMap& m_d;
  int m_grid;
  std::vector<std::vector<std::uint32_t>> m_cells;
};

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}

// The triangles the cut must go through the constrained triangulation: those the template's
// segments and landmarks touch, those the triangulation would not keep as they are (no area in
// the domain, or vertices on the same point) with every triangle around them. Empty where the
// disk map holds a triangle flipped against the others: then every triangle is cut (an
// overlap could reach anywhere).
std::vector<char> triangles_to_cut(const DiskMap& disk, const DomainGrid& grid,
                                   const FaceTemplate& t, const std::vector<Vec2>& landmarks) {
  const auto& tris = disk.closed.triangles;
  const auto& uv = disk.uv;
  std::vector<char> cut(tris.size(), 0);
  std::size_t ccw = 0, cw = 0;
  std::vector<std::uint32_t> around;  // vertices whose every triangle is cut
  for (std::size_t ti = 0; ti < tris.size(); ++ti) {
    const Tri& x = tris[ti];
    const double o = orientation(uv[x[0]], uv[x[1]], uv[x[2]]);
    if (o > 0) ++ccw;
    if (o < 0) ++cw;
    if (o == 0) around.insert(around.end(), x.begin(), x.end());
  }
  if (ccw && cw) return {};
  // Vertices on the same point of the domain.
  std::vector<std::uint32_t> order(uv.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return uv[a] < uv[b]; });
  for (std::size_t k = 0; k + 1 < order.size(); ++k)
    if (uv[order[k]] == uv[order[k + 1]])
      around.push_back(order[k]), around.push_back(order[k + 1]);
  if (!around.empty()) {
    std::vector<char> marked(uv.size(), 0);
    for (auto v : around) marked[v] = 1;
    for (std::size_t ti = 0; ti < tris.size(); ++ti)
      for (auto v : tris[ti])
        if (marked[v]) cut[ti] = 1;
  }
  std::vector<std::uint32_t> stamp(tris.size(), 0);
  std::uint32_t mark = 0;
  const auto select = [&](std::uint32_t ti) { cut[ti] = 1; };
  for (const auto& e : t.edges())
    grid.near_segment(landmarks[std::size_t(e[0])], landmarks[std::size_t(e[1])], stamp, ++mark,
                      select);
  for (const Vec2& p : landmarks) grid.near_segment(p, p, stamp, ++mark, select);
  return cut;
}

// Disk-map vertices on the same point as an earlier one are that one in the triangulation: they
// leave the overlay, and the numbers after them close up.
void drop_merged(Overlay& o, const std::vector<CDTPlus::Vertex_handle>& vh) {
  const auto merged = [&](std::size_t v) {
    return v < vh.size() && vh[v] != CDTPlus::Vertex_handle() &&
           vh[v]->info().source != std::int64_t(v);
  };
  std::vector<std::uint32_t> remap(o.domain.size());
  std::uint32_t kept = 0;
  bool any = false;
  for (std::size_t v = 0; v < remap.size(); ++v) {
    any = any || merged(v);
    remap[v] = merged(v) ? remap[std::size_t(vh[v]->info().source)] : kept++;
  }
  if (!any) return;
  Overlay out;
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (merged(v)) continue;
    out.domain.push_back(o.domain[v]);
    out.mesh.positions.push_back(o.mesh.positions[v]);
    out.source.push_back(o.source[v]);
    out.weights.push_back(std::move(o.weights[v]));
  }
  out.mesh.triangles = std::move(o.mesh.triangles);
  for (Tri& x : out.mesh.triangles)
    for (auto& v : x) v = remap[v];
  out.parent = std::move(o.parent);
  out.paths = std::move(o.paths);
  for (auto& path : out.paths)
    for (auto& v : path) v = remap[v];
  for (auto v : o.landmark_vertex) out.landmark_vertex.push_back(remap[v]);
  o = std::move(out);
}

}  // namespace

Overlay overlay_template(const DiskMap& disk, const FaceTemplate& t,
                         const std::vector<Vec2>& landmarks, const std::string& what) {
  const auto& tris = disk.closed.triangles;
  const std::size_t nv = disk.closed.positions.size();
  const DomainGrid grid(disk, 256);
  // Only the triangles the template's edges run through are cut, in one constrained
  // triangulation of their vertices and edges with the template's segments: the rest stay as
  // they are. Their edges where they meet the triangles left whole must come out of the
  // triangulation whole; where one does not, every triangle is cut.
  std::vector<char> cut = triangles_to_cut(disk, grid, t, landmarks);
  for (int attempt = 0;; ++attempt) {
    const bool all = cut.empty();
    if (all) cut.assign(tris.size(), 1);
    CDTPlus cdt;
    std::vector<CDTPlus::Vertex_handle> vh(nv);
    std::vector<char> used(nv, 0);
    for (std::size_t ti = 0; ti < tris.size(); ++ti)
      if (cut[ti])
        for (auto v : tris[ti]) used[v] = 1;
    CDTPlus::Vertex_handle hint;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!used[v]) continue;
      vh[v] = hint =
          cdt.insert(K::Point_2(disk.uv[v][0], disk.uv[v][1]),
                     hint == CDTPlus::Vertex_handle() ? CDTPlus::Face_handle() : hint->face());
      // Vertices on the same point are one vertex of the triangulation: the first names it.
      if (hint->info().source < 0) hint->info().source = std::int64_t(v);
    }
    // Per edge of a cut triangle: how many cut triangles hold it (1 on the border of the cut).
    std::unordered_map<std::uint64_t, int> edge_uses;
    for (std::size_t ti = 0; ti < tris.size(); ++ti)
      if (cut[ti])
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = tris[ti][std::size_t(k)], b = tris[ti][std::size_t((k + 1) % 3)];
          if (edge_uses[edge_key(a, b)]++ == 0 && vh[a] != vh[b])
            cdt.insert_constraint(vh[a], vh[b]);
        }
    std::vector<CDTPlus::Vertex_handle> lh;
    for (std::size_t i = 0; i < landmarks.size(); ++i)
      lh.push_back(cdt.insert(K::Point_2(landmarks[i][0], landmarks[i][1])));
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
    if (!all) {
      bool whole = true;
      for (const auto& [key, uses] : edge_uses) {
        const std::uint32_t a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
        if (uses == 1 && (vh[a] == vh[b] || !cdt.is_edge(vh[a], vh[b]))) {
          whole = false;
          break;
        }
      }
      if (!whole) {
        cut.clear();
        continue;
      }
    }

    Overlay o;
    // The disk map's vertices keep their numbers; the triangulation's new ones follow, placed on
    // the surface by the disk-map triangle that holds them.
    o.domain = disk.uv;
    o.mesh.positions = disk.closed.positions;
    o.source.resize(nv);
    o.weights.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      o.source[v] = std::int64_t(v);
      o.weights[v] = {{std::uint32_t(v), 1.0}};
    }
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
      if (v->info().source >= 0) {
        v->info().index = std::uint32_t(v->info().source);
        continue;
      }
      const Vec2 p{v->point().x(), v->point().y()};
      v->info().index = std::uint32_t(o.domain.size());
      o.domain.push_back(p);
      o.source.push_back(-1);
      std::array<double, 3> b{1, 0, 0};
      const Tri& x = tris[grid.locate(p, b)];
      for (double& c : b) c = std::max(c, 0.0);
      const double s = b[0] + b[1] + b[2];
      o.mesh.positions.push_back((b[0] / s) * disk.closed.positions[x[0]] +
                                 (b[1] / s) * disk.closed.positions[x[1]] +
                                 (b[2] / s) * disk.closed.positions[x[2]]);
      o.weights.push_back({{x[0], b[0] / s}, {x[1], b[1] / s}, {x[2], b[2] / s}});
    }
    // Triangles left whole, counter-clockwise in the domain as the triangulation's are.
    for (std::uint32_t ti = 0; ti < tris.size(); ++ti) {
      if (cut[ti]) continue;
      Tri x = tris[ti];
      if (orientation(disk.uv[x[0]], disk.uv[x[1]], disk.uv[x[2]]) < 0) std::swap(x[1], x[2]);
      o.parent.push_back(ti);
      o.mesh.triangles.push_back(x);
    }
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      const Tri tri{f->vertex(0)->info().index, f->vertex(1)->info().index,
                    f->vertex(2)->info().index};
      const Vec2 c{(o.domain[tri[0]][0] + o.domain[tri[1]][0] + o.domain[tri[2]][0]) / 3,
                   (o.domain[tri[0]][1] + o.domain[tri[1]][1] + o.domain[tri[2]][1]) / 3};
      std::array<double, 3> b{1, 0, 0};
      const std::uint32_t parent = grid.locate(c, b);
      // A free-border domain is not convex: the triangulation's faces in its concavities lie
      // on no surface; nor do those between the triangles it cuts over the ones left whole.
      if (!cut[parent] || std::min({b[0], b[1], b[2]}) < -1e-7) continue;
      o.parent.push_back(parent);
      o.mesh.triangles.push_back(tri);
    }
    for (std::size_t i = 0; i < edges.size(); ++i) {
      std::vector<std::uint32_t> path;
      for (auto it = cdt.vertices_in_constraint_begin(cids[i]);
           it != cdt.vertices_in_constraint_end(cids[i]); ++it)
        path.push_back((*it)->info().index);
      if (path.front() != lh[std::size_t(edges[i][0])]->info().index)
        std::reverse(path.begin(), path.end());
      o.paths.push_back(std::move(path));
    }
    for (const auto& h : lh) o.landmark_vertex.push_back(h->info().index);
    drop_merged(o, vh);
    return o;
  }
}

}  // namespace furrow::mesh
