// The topology template: a coarse patch layout whose vertices are placed on every face
// (landmarks), with each patch's polygon in the shared atlas, its region and whether it carries
// expression wrinkles. Its connectivity is the same for every face; only positions differ.
//
// File format (JSON, documented in docs/templates.md):
//   { "format": "furrow-face-template", "version": 1, "name": "face68",
//     "vertices": [ { "name": "jaw_00", "ibug68": 0, "uv": [u, v] },
//                   { "name": "forehead_3", "uv": [u, v],
//                     "derived": { "brow_19": 1.0, "brow_21": 0.225, ... } }, ... ],
//     "patches":  [ { "vertices": ["jaw_00", "jaw_01", "eye_36"], "region": "cheek",
//                     "masked": false }, ... ] }
// A patch's atlas polygon is the `uv` of its vertices in order: counter-clockwise, convex (mean
// value coordinates are flip-free only then), inside [0,1]^2. A derived vertex is an affine
// combination (weights summing to 1) of placed vertices, snapped to the surface: it reaches
// where the 68 landmarks do not (the forehead up to the hairline).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

struct TemplateVertex {
  std::string name;
  Vec2 uv{0, 0};
  int ibug68 = -1;                        // index in the iBUG 68-point scheme, or -1
  std::map<std::string, double> derived;  // empty for a placed vertex
  bool is_derived() const { return !derived.empty(); }
};

struct TemplatePatch {
  std::vector<int> vertices;  // 3 or 4 template vertex indices, counter-clockwise in the atlas
  std::string region;
  bool masked = false;  // no expression wrinkles here (nose, eyes, lips)
};

struct FaceTemplate {
  std::string name;
  std::string description;
  std::vector<TemplateVertex> vertices;
  std::vector<TemplatePatch> patches;

  int vertex_index(const std::string& name) const;  // -1 when absent
  // The region labels in first-use order; region_id(label) is the index in it.
  std::vector<std::string> regions() const;
  int region_id(const std::string& label) const;
  // The regions a label names: the region of that name, else both sides of a region split at
  // the midline ("brow" names "brow_l" and "brow_r"), so that weights written for a whole
  // region keep working; empty when it names none.
  std::vector<int> regions_named(const std::string& label) const;
  // Template edges (vertex pairs, smaller index first), each once, in a stable order.
  std::vector<std::array<int, 2>> edges() const;
  // The patch(es) on each side of every edge of edges(): {left, right}, -1 for a chart border.
  std::vector<std::array<int, 2>> edge_patches() const;
};

// Throws InputError naming `what` when the template breaks a rule of the format: unknown or
// duplicate names, a patch that is not a convex counter-clockwise polygon of 3 or 4 vertices,
// an edge shared by more than two patches or used twice in one direction, patches not forming
// one connected chart, derived weights that do not sum to 1 or name derived vertices.
void validate(const FaceTemplate& t, const std::string& what);

// A region label without its side ("brow" for "brow_l" or "brow_r"); the label itself when it
// has none.
std::string region_without_side(const std::string& label);
// The template's regions for a message: "brow_l, brow_r, cheek_l, ... (a name without _l or _r
// names both sides)".
std::string region_list(const FaceTemplate& t);

FaceTemplate read_face_template(const std::string& path);
FaceTemplate parse_face_template(const std::string& json_text, const std::string& what);
std::string face_template_to_json(const FaceTemplate& t);

// The face template shipped with furrow (templates/face68.json, embedded at build time).
const FaceTemplate& default_face_template();
const std::string& default_face_template_json();

// Which patch contains atlas point `uv` (-1: none) and its barycentric coordinates in it (for
// a quad, mean value coordinates over its four corners).
struct PatchPoint {
  int patch = -1;
  std::array<double, 4> weights{0, 0, 0, 0};
};
class PatchLocator {
 public:
  explicit PatchLocator(const FaceTemplate& t);
  PatchPoint locate(const Vec2& uv) const;

 private:
  const FaceTemplate* m_template;
};

}  // namespace furrow::mesh
