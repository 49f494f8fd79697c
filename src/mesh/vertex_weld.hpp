// Vertices a file splits for its per-vertex attributes, made one again (private to the mesh
// layer). glTF, and PLY with per-vertex texture coordinates, split a vertex wherever its UV or
// normal differ (a UV seam, a hard edge), so one point of the surface is several vertices at the
// same position and the mesh falls apart along its seams: a face in pieces (its landmarks "on
// another piece"), smoothing and correspondence cut at every seam. Vertices at exactly the same
// position are made one, as an OBJ's are; the UVs and normals stay per corner (`triangle_uvs`,
// `triangle_normals` keep the file's indices, so set them before welding).
#pragma once

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh::detail {

void weld_split_vertices(Mesh& mesh);

}  // namespace furrow::mesh::detail
