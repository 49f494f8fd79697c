// Private to the mesh layer: a mouth that the mesh closes (closed lips that fold into a mouth bag,
// or into the inside of a closed head) is cut open: the region's enclosed surface behind it is
// cut away. The mouth is then a hole of the region, as an open mouth is, and no lip patch can
// take in what lay behind it.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::mesh {

// `kept` (per triangle of `face`) is the region so far; the pockets' triangles leave it, and the
// opening's landmarks move onto the cut's edge (upper ones onto its upper arc). An
// opening with a border of the mesh near its landmarks is open and stays as it is. What is left
// of a pocket beyond the cut is an island of the region, which the region drops.
// Returns the openings cut, each with the number of triangles cut away (CorrespondReport::
// pockets_cut).
std::vector<std::pair<std::string, std::size_t>> cut_pockets(const Mesh& face,
                                                             const FaceTemplate& t,
                                                             std::vector<SurfacePoint>& landmarks,
                                                             std::vector<std::uint8_t>& kept);

}  // namespace furrow::mesh
