// Private to the mesh layer: a face region laid flat (within [-1, 1]^2), the domain in which
// the template's edges are traced as straight segments.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

struct DiskMap {
  // `region` with its holes closed: every border but the longest gets a fan around a new
  // vertex at its centroid (appended), so that the region is a disk.
  Mesh closed;
  std::size_t region_vertices = 0, region_triangles = 0;  // the first ones are the region's
  std::vector<Vec2> uv;                                   // per vertex of `closed`, in [-1, 1]^2
  bool conformal = false;  // least squares conformal (free border); else mean value onto a circle
  // Per added centre vertex (index - region_vertices): the border loop it is the mean of.
  std::vector<std::vector<std::uint32_t>> fill_loops;
};

// Throws InputError naming `what` when the region is not a manifold surface of disk topology
// once its holes are closed (a handle, or several pieces).
DiskMap parameterize_disk(const Mesh& region, const std::string& what);

}  // namespace furrow::mesh
