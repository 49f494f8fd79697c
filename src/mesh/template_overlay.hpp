// Private to the mesh layer: the template's edges traced on a face as straight segments in its
// disk domain (so that they never cross while the template's triangles keep their orientation
// there), and the face cut along them: a constrained triangulation of the domain that holds
// every mesh edge and every template segment (CGAL), mapped back onto the surface.
#pragma once

#include <string>
#include <vector>

#include "disk_parameterize.hpp"
#include "furrow/mesh/face_template.hpp"

namespace furrow::mesh {

struct Overlay {
  Mesh mesh;                         // the cut surface: every triangle inside one input triangle
  std::vector<Vec2> domain;          // per vertex, in the disk
  std::vector<std::int64_t> source;  // per vertex: the disk map's vertex it is, or -1
  // Per vertex: the disk map's vertices it is made of and their weights (one of weight 1 for a
  // vertex of the disk map; a triangle's corners for an intersection).
  std::vector<std::vector<std::pair<std::uint32_t, double>>> weights;
  std::vector<std::uint32_t> parent;  // per triangle: the disk map's triangle it lies in
  std::vector<std::vector<std::uint32_t>>
      paths;  // per template edge (t.edges() order): its vertices, low to high
  std::vector<std::uint32_t> landmark_vertex;  // per template vertex
};

// `landmarks` are the template vertices' positions in the domain.
Overlay overlay_template(const DiskMap& disk, const FaceTemplate& t,
                         const std::vector<Vec2>& landmarks, const std::string& what);

}  // namespace furrow::mesh
