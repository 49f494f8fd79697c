// Binary glTF 2.0 out (tinygltf): one triangle mesh with named morph targets (the transferred
// expressions), a weights animation (a take), normals, UVs and MikkTSpace tangents, and a
// material whose normal texture is a file beside the .glb.
//
// glTF carries attributes per vertex, so furrow's per-corner UVs, normals and tangents split a
// position where they differ (a UV seam, a mirrored tangent). glTF has no UDIM tiles: each tile
// the triangles' UVs fall in (by their centroid) is a primitive of its own, its UVs moved into
// 0-1 and its material naming that tile's normal map. UVs are written with glTF's
// origin at the top left (v = 1 - v of furrow's OBJ convention), which is where furrow's maps
// have their row 0, so a furrow map is the texture as it is. The tangents are those the maps are
// encoded against (mikktspace_tangents on furrow's own UVs), written as they are: furrow's
// bitangent sign * cross(N, T) points along +v of the OBJ convention, which is up in the image,
// glTF's +Y of a normal texture (mikktspace.hpp "Decoding").
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/mikktspace.hpp"

namespace furrow::mesh {

struct GltfScene {
  std::string name;  // the mesh's and the node's
  // Positions, triangles, per-corner UVs and normals (unit; a zero normal is written as the
  // triangle's). UVs are required where `tangents` or a normal texture is given.
  Mesh mesh;
  std::vector<Tangent> tangents;  // per corner (mikktspace_tangents(mesh)); empty: none written

  // Morph targets: per target, the absolute positions (one per mesh.positions) and normals (one
  // per mesh.normals; empty: no normal morph); written as differences from the mesh's, named in
  // mesh.extras.targetNames (the convention three.js, Blender and Babylon read).
  std::vector<std::string> target_names;
  std::vector<std::vector<Vec3>> target_positions;
  std::vector<std::vector<Vec3>> target_normals;

  // The animation of the targets' weights: keyframe times in seconds, increasing, and per key
  // one weight per target, linearly interpolated. No keys: no animation.
  std::string animation_name;
  std::vector<double> times;
  std::vector<std::vector<float>> weights;

  // The normal maps, tangent-space PNGs beside the .glb (their names, no folders), by UDIM tile
  // (1001: UVs 0-1, 1002: u 1-2, 1011: v 1-2); a tile without one has none.
  std::map<int, std::string> normal_textures;
};

// Writes `path` (.glb) through a temporary file renamed into place. Throws InputError when the
// scene disagrees with itself (sizes, a non-increasing time), naming `what` and the value, and
// OutputError when the file cannot be written.
void write_glb(const std::string& path, const GltfScene& scene, const std::string& what);

}  // namespace furrow::mesh
