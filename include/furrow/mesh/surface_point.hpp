// A point on a mesh's surface: its triangle and barycentric coordinates there, and where the
// nearest-point queries that landmarks, alignment and correspondence all use come from.
#pragma once

#include <memory>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

struct SurfacePoint {
  std::uint32_t triangle = 0;
  std::array<double, 3> bary{1, 0, 0};
  Vec3 position{0, 0, 0};
};

// Barycentric coordinates of p (projected into the triangle's plane) in triangle t.
std::array<double, 3> barycentric(const Mesh& mesh, std::uint32_t t, const Vec3& p);

// Nearest points on a fixed mesh (an AABB tree over its triangles; CGAL inside).
class SurfaceLocator {
 public:
  explicit SurfaceLocator(const Mesh& mesh);
  ~SurfaceLocator();
  SurfaceLocator(const SurfaceLocator&) = delete;
  SurfaceLocator& operator=(const SurfaceLocator&) = delete;

  SurfacePoint closest(const Vec3& p) const;
  // Where the line through p along `direction` meets the surface nearest p, among triangles
  // facing that way (so that a point inside a head lands on its skin, not on an eye socket or
  // the teeth behind it); closest(p) when the line meets none. With `allowed` (per triangle),
  // only the triangles it marks count: a point near an eye lands on the face's own piece, not
  // on an eyeball in front of the socket.
  SurfacePoint project_along(const Vec3& p, const Vec3& direction,
                             const std::vector<std::uint8_t>* allowed = nullptr) const;
  // Whether the segment from p along `direction` (not normalized) to p + direction meets the
  // surface.
  bool segment_hits(const Vec3& p, const Vec3& direction) const;
  // The unit normal of triangle t.
  Vec3 triangle_normal(std::uint32_t t) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace furrow::mesh
