// Ground-truth faces (docs/method.md "Ground-truth evaluation"): an example person and a target
// person, each neutral and in expressions, generated so that the target's true expression
// normals exist. Deterministic for a seed.
//
// A face is a height field around a vertical axis (cylindrical coordinates, centimetres, the
// face towards +z): arc length s = 10 theta and height y, laid out like furrow's face68
// template (its atlas is the same cylindrical projection), so the 68 landmarks sit where the
// template expects them and the features (eye sockets, nose, cheekbones, lips, chin) are built
// around them. Persons differ in proportions and feature sizes (large scale) and in their own
// details: pores (noise) and aging lines in fixed places, some on the forehead and at the outer
// eye corners, where expression wrinkles also form, so that an uncancelled transfer leaks them.
// Expressions move the skin (brows up, brows together and down, mouth corners out and up) and
// add wrinkles defined in template (atlas) coordinates: forehead furrows, glabellar lines,
// crow's feet, nasolabial folds. Wrinkles, pores and aging lines are displacement along the
// surface normal; normals are those of the displaced surface (first order in the displacement:
// tangents X_s + d_s n, X_y + d_y n, as a renderer's displacement does).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh.hpp"

namespace furrow::pipeline::synth {

enum class Expression { neutral, brows_up, frown, smile };
const char* to_string(Expression e);
const std::vector<Expression>& expressions();  // brows_up, frown, smile

struct Person {
  std::string name;
  std::uint32_t seed = 1;
  double width = 1.0;             // face width factor
  double height = 1.0;            // face height factor
  double nose = 1.0;              // nose protrusion factor
  double cheeks = 1.0;            // cheekbone factor
  double pores = 0.006;           // pore depth, cm
  int columns = 560, rows = 400;  // grid of the mesh (topology)
  bool flip_diagonals = false;    // the other triangulation of the grid's quads
  // Aging lines: (atlas u, atlas v, length along u, angle in radians, depth cm).
  struct Line {
    double u, v, length, angle, depth;
  };
  std::vector<Line> aging;
};

Person example_person();  // the examples' person (aging lines across forehead and eye corners)
Person target_person();   // another person (other proportions, pores, lines; another topology)

// What the generator knows of a face: the mesh (UVs: the own layout, (s, y) scaled to [0, 1]),
// its landmark set for `t` (the 68 iBUG points), and evaluators for maps.
struct Face {
  mesh::Mesh mesh;
  mesh::LandmarkSet landmarks;
};

// The mesh is the large-scale face (the head moved by the expression), as a capture's tracked
// mesh is; the fine geometry (pores, aging lines, wrinkles) is in the normal maps. With
// `displaced`, the mesh carries the displacement too (with the person's own details or not):
// its vertices are 0.6 mm apart, so it resolves wrinkles and aging lines and pores only in part:
// the demo's dense example set, a scan's meshes. Transferred as they are, their wrinkles would
// move as shape while the details add them again; the split (docs/method.md 4.1) prevents it.
Face make_face(const Person& p, Expression e, const mesh::FaceTemplate& t, bool displaced = false,
               bool own_details = true);

// The face into the template's atlas from its own landmark set, as a scan with landmarks goes
// (mesh::place_on_surface, then mesh::correspond); `what` names it in errors.
mesh::Correspondence correspond(const Face& face, const mesh::FaceTemplate& t,
                                const std::string& what);

// The face's true object-space normal map in its own UVs, size x size, 4 channels (n, 1 on the
// surface). `own_details`: with the person's pores and aging lines (an example's scan) or
// without (the target's truth when the target is given as a mesh without a detail map).
map::Map true_normals(const Person& p, Expression e, int size, bool own_details);

// Where the wrinkles of `e` are (1) and where the person's aging lines are (1), in own UVs.
map::Map wrinkle_region(const Person& p, Expression e, int size);
map::Map aging_region(const Person& p, int size);
// Where the generator laid mesh vertex `v` out in the template's atlas, and the centimetres per
// atlas unit (across, up): the registration a correspondence can be measured against.
mesh::Vec2 atlas_uv_of_vertex(const Person& p, std::size_t v);
mesh::Vec2 cm_per_atlas_unit(const Person& p);

// Per texel: the surface area it covers (cm^2), for area-weighted measures.
map::Map texel_area(const Person& p, Expression e, int size);

}  // namespace furrow::pipeline::synth
