// A face's landmarks: where each template vertex lies on that face, as a mesh vertex index or
// a 3D point (snapped to the surface). Derived template vertices that a file leaves out are
// computed from their definition (an affine combination of placed ones) and snapped.
//
// Files (JSON, docs/templates.md):
//   { "format": "furrow-landmarks", "version": 1, "template": "face68", "mesh": "face.obj",
//     "landmarks": { "jaw_00": { "vertex": 1225 }, "forehead_1": { "point": [x, y, z] } } }
// Also read: ICT-FaceKit's vertex_indices.json (`idx_to_landmark_verts`, the 68 points as
// vertex indices) and { "ibug68": [ 68 entries, each a vertex index or [x, y, z] ] }.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::mesh {

struct Landmark {
  bool given = false;
  std::int64_t vertex = -1;  // >= 0: this mesh vertex; otherwise `point`
  Vec3 point{0, 0, 0};
};

struct LandmarkSet {
  std::string template_name;
  std::string mesh;              // the mesh file they were placed on (informative)
  std::vector<Landmark> points;  // one per template vertex
};

LandmarkSet read_landmarks(const std::string& path, const FaceTemplate& t);
LandmarkSet parse_landmarks(const std::string& json_text, const FaceTemplate& t,
                            const std::string& what);
void write_landmarks(const std::string& path, const LandmarkSet& set, const FaceTemplate& t);

// Every template vertex on the surface: given vertices as they are, given points snapped,
// derived vertices that were not given computed and snapped. Throws InputError naming `what`
// and the template vertex when a placed vertex is missing or a vertex index is out of range.
std::vector<SurfacePoint> place_on_surface(const Mesh& mesh, const SurfaceLocator& locator,
                                           const FaceTemplate& t, const LandmarkSet& set,
                                           const std::string& what);

// A face's forward direction from points on it: the normal of the plane that fits them best
// (their direction of least spread), turned to agree with the surface normals there.
Vec3 face_forward(const std::vector<SurfacePoint>& points, const SurfaceLocator& locator);

// The surface point of mesh vertex v (a corner of one of its triangles).
SurfacePoint vertex_point(const Mesh& mesh, std::uint32_t v);

}  // namespace furrow::mesh
