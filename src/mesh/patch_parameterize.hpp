// Private to the mesh layer: one patch onto its atlas polygon (CGAL's mean value coordinates
// with the border fixed where the traced paths put it), and the per-patch measures.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/correspondence.hpp"

namespace furrow::mesh {

// `triangles` of `mesh` form the patch; its border vertices already have atlas_uv (in_atlas);
// its interior vertices receive theirs. Throws InputError naming `what` when the patch is not a
// disk or the solve fails.
PatchReport parameterize_patch(const Mesh& mesh, const std::vector<std::uint32_t>& triangles,
                               std::vector<Vec2>& atlas_uv, std::vector<std::uint8_t>& in_atlas,
                               const std::string& what);

// Flips and stretch of every patch, from the UVs as they are.
std::vector<PatchReport> measure_patches(const Mesh& mesh, const std::vector<int>& triangle_patch,
                                         const std::vector<Vec2>& atlas_uv,
                                         std::size_t patch_count);

}  // namespace furrow::mesh
