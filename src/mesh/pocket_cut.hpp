// Private to the mesh layer: a mouth that the mesh closes (closed lips that fold into a mouth bag,
// or into the inside of a closed head) is cut open: the region's enclosed surface behind it is
// cut away. The mouth is then a hole of the region, as an open mouth is, and no lip patch can
// take in what lay behind it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::mesh {

struct PocketCut {
  std::string opening;        // "mouth"
  std::size_t triangles = 0;  // input triangles cut away
};

// `kept` (per triangle of `face`) is the region so far; the pockets' triangles leave it, and an
// opening's landmarks that lay on them move to their nearest vertex on the pocket's edge. An
// opening with a border of the mesh near its landmarks is open and stays as it is. What is left
// of a pocket beyond the cut is an island of the region, which the region drops.
std::vector<PocketCut> cut_pockets(const Mesh& face, const FaceTemplate& t,
                                   std::vector<SurfacePoint>& landmarks,
                                   std::vector<std::uint8_t>& kept);

}  // namespace furrow::mesh
