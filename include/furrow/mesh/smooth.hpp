// Shape smoothing by mean curvature flow (CGAL's Polygon_mesh_processing::smooth_shape,
// Desbrun et al. 1999): a mesh's fine geometry (wrinkles, folds) flattened while its large
// shape stays, border vertices held. Used to make the coarse face of a detailed one (a coarse
// capture of a sculpted expression, docs/method.md "Ground-truth evaluation").
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

// `time`: the flow's step per iteration, in squared mesh units (larger smooths more);
// `iterations` steps. Returns the smoothed positions (same vertices). Throws InputError naming
// `what` when the triangles do not form a manifold surface CGAL can flow.
std::vector<Vec3> smooth_shape(const Mesh& mesh, double time, int iterations,
                               const std::string& what);

}  // namespace furrow::mesh
