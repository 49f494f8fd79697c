#include "furrow/mesh/surface_point.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <limits>

namespace furrow::mesh {

std::array<double, 3> barycentric(const Mesh& mesh, std::uint32_t t, const Vec3& p) {
  const Vec3& a = mesh.positions[mesh.triangles[t][0]];
  const Vec3& b = mesh.positions[mesh.triangles[t][1]];
  const Vec3& c = mesh.positions[mesh.triangles[t][2]];
  const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1);
  const double d20 = dot(v2, v0), d21 = dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (den <= 0) return {1, 0, 0};  // a degenerate triangle: its first corner
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

using Kernel = CGAL::Simple_cartesian<double>;
using Triangle3 = Kernel::Triangle_3;
using TriIter = std::vector<Triangle3>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriIter>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

struct SurfaceLocator::Impl {
  const Mesh* mesh;
  std::vector<Triangle3> triangles;
  Tree tree;
};

SurfaceLocator::SurfaceLocator(const Mesh& mesh) : m(std::make_unique<Impl>()) {
  m->mesh = &mesh;
  m->triangles.reserve(mesh.triangles.size());
  for (const Tri& t : mesh.triangles) {
    const auto P = [&](int c) {
      const Vec3& p = mesh.positions[t[c]];
      return Kernel::Point_3(p[0], p[1], p[2]);
    };
    m->triangles.emplace_back(P(0), P(1), P(2));
  }
  m->tree.insert(m->triangles.cbegin(), m->triangles.cend());
  m->tree.accelerate_distance_queries();
}

SurfaceLocator::~SurfaceLocator() = default;

SurfacePoint SurfaceLocator::closest(const Vec3& p) const {
  const auto hit = m->tree.closest_point_and_primitive(Kernel::Point_3(p[0], p[1], p[2]));
  SurfacePoint s;
  s.triangle = std::uint32_t(hit.second - m->triangles.cbegin());
  s.position = {hit.first.x(), hit.first.y(), hit.first.z()};
  s.bary = barycentric(*m->mesh, s.triangle, s.position);
  for (double& b : s.bary) b = std::clamp(b, 0.0, 1.0);
  const double sum = s.bary[0] + s.bary[1] + s.bary[2];
  for (double& b : s.bary) b /= sum;
  return s;
}

bool SurfaceLocator::segment_hits(const Vec3& p, const Vec3& direction) const {
  const Vec3 q = p + direction;
  return m->tree.do_intersect(
      Kernel::Segment_3(Kernel::Point_3(p[0], p[1], p[2]), Kernel::Point_3(q[0], q[1], q[2])));
}

Vec3 SurfaceLocator::triangle_normal(std::uint32_t t) const {
  const Mesh& mesh = *m->mesh;
  const Tri& tri = mesh.triangles[t];
  return normalized(cross(mesh.positions[tri[1]] - mesh.positions[tri[0]],
                          mesh.positions[tri[2]] - mesh.positions[tri[0]]));
}

SurfacePoint SurfaceLocator::project_along(const Vec3& p, const Vec3& direction,
                                           const std::vector<std::uint8_t>* allowed) const {
  const Vec3 n = normalized(direction);
  if (length(n) == 0) return closest(p);
  const Kernel::Line_3 line(Kernel::Point_3(p[0], p[1], p[2]), Kernel::Vector_3(n[0], n[1], n[2]));
  using Intersection = Tree::Intersection_and_primitive_id<Kernel::Line_3>::Type;
  std::vector<Intersection> hits;
  m->tree.all_intersections(line, std::back_inserter(hits));
  double best = std::numeric_limits<double>::infinity();
  SurfacePoint s;
  bool found = false;
  for (const auto& h : hits) {
    const Kernel::Point_3* q = boost::get<Kernel::Point_3>(&h.first);
    if (!q) continue;  // the line runs inside a triangle's plane
    const std::uint32_t t = std::uint32_t(h.second - m->triangles.cbegin());
    if (dot(triangle_normal(t), n) <= 0) continue;
    if (allowed && (t >= allowed->size() || !(*allowed)[t])) continue;
    const Vec3 x{q->x(), q->y(), q->z()};
    const double d = length(x - p);
    if (d < best) {
      best = d;
      s.triangle = t;
      s.position = x;
      found = true;
    }
  }
  if (!found) return closest(p);
  s.bary = barycentric(*m->mesh, s.triangle, s.position);
  for (double& b : s.bary) b = std::clamp(b, 0.0, 1.0);
  const double sum = s.bary[0] + s.bary[1] + s.bary[2];
  for (double& b : s.bary) b /= sum;
  return s;
}

}  // namespace furrow::mesh
