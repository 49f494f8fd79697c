// Private to the mesh layer: splitting a file's polygon into triangles.
#pragma once

#include <array>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

// Corner triples into `ring`. Quads split along their shorter diagonal (the flatter split on
// scanned skin); larger polygons fan from the corner that gives the best smallest angle, which
// is exact for the convex polygons that face meshes carry. Fewer than 3 corners give none.
std::vector<std::array<unsigned, 3>> triangulate_polygon(const std::vector<Vec3>& ring);

}  // namespace furrow::mesh
