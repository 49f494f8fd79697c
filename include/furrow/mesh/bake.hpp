// Baking a face into maps (docs/method.md 1.4): every triangle rasterized in atlas space (or in the
// face's own UV layout) into the object-space unit normal, the support mask, the feathered
// transfer weight and region weights, the region id, the position and the tangent dP/du; then
// padded outward so that bilinear lookups and mipmaps never see background. On host threads.
#pragma once

#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/udim.hpp"

namespace furrow::mesh {

enum class BakeSpace { atlas, own_uvs };

// The per-vertex fields a bake interpolates besides the normal: the transfer weight (0 on masked
// patches, ramping to 1 over `feather` along the surface) and the region weights (1 inside a
// region, feathered over `feather` at its borders, summing to 1), by Dijkstra along the mesh's
// edges. They depend on the mesh, its patches and the feather, not on the shape's small
// motions: a face's frames compute them once (BakeOptions::fields).
struct VertexFields {
  std::vector<float> transfer;                     // per vertex of c.mesh
  std::vector<std::vector<float>> region_weights;  // per FaceTemplate::regions(), per vertex
};
VertexFields vertex_fields(const Correspondence& c, const FaceTemplate& t, double feather);

struct BakeOptions {
  int size = 4096;
  BakeSpace space = BakeSpace::atlas;
  int padding = 4;       // texels grown outward from the surface (support stays 0 there)
  double feather = 0.5;  // transfer and region feathering, in mesh units (5 mm for centimetres)
  int threads = 0;       // 0: all hardware threads
  // Optional displacement map in the face's own UV layout: normals of P + scale * (d - mid) n.
  const map::Map* displacement = nullptr;
  double displacement_scale = 0;
  double displacement_mid = 0.5;
  // Optional normal map in the face's own UV layout (object space, 3 or more channels): the
  // baked normal is its normalized bilinear sample (a scan's detailed normals carried into the
  // atlas) instead of the mesh's smooth normal.
  const map::Map* normal_map = nullptr;
  // Own-UV bakes of meshes whose pieces share UV space (ICT-FaceKit's eyes and teeth overlap
  // its skin's UVs; they belong to other texture sets): triangles marked here are drawn last,
  // so that they win where pieces overlap (see skin_triangles()).
  const std::vector<std::uint8_t>* on_top = nullptr;
  // Own-UV bakes: the UDIM tile whose square the map holds (mesh/udim.hpp); the displacement and
  // normal maps given are that tile's.
  int tile = k_first_udim;
  // Precomputed vertex_fields() for this correspondence's mesh (same vertex count and regions),
  // used instead of feathering anew; `feather` is then theirs.
  const VertexFields* fields = nullptr;
  // The transfer and region weights, the region ids and the tangents: what a target needs. An
  // example's bake for extraction needs only its normals, support and positions (at 4096 the
  // rest is 4 channels and one per region, 2 GB a face with face68's regions), and leaves them
  // empty without it.
  bool weights = true;
};

struct BakedMaps {
  map::Map normal;     // 3 channels: unit object-space normal (padded)
  map::Map support;    // 1: 1 on the surface, 0 elsewhere
  map::Map transfer;   // 1: 0 on masked patches, ramping to 1 over `feather`
  map::Map region_id;  // 1: the region's index in FaceTemplate::regions(), -1 off the surface
  std::vector<map::Map> region_weights;  // one per region, 1 channel, summing to 1 on the surface
  map::Map position;                     // 3
  map::Map tangent;                      // 3: dP/du in the bake's UV space
  std::size_t covered = 0;               // texels on the surface

  // The normal with the support as a 4th channel (n, m): the form the ops take.
  map::Map normal_and_support() const;
};

// A 3-channel normal map with a 1-channel support as its 4th channel (n, m).
map::Map normal_and_support(const map::Map& normal, const map::Map& support);

// Throws InputError naming `what` when the bake space needs UVs the face does not have, or
// the displacement's UV layout is missing.
BakedMaps bake(const Correspondence& c, const FaceTemplate& t, const BakeOptions& options,
               const std::string& what);

// An atlas map carried into the face's own UV layout (the pipeline's outputs): each own-UV
// texel takes the atlas map's bilinear value where its surface point lies in the atlas; seams
// are dilated by `padding` texels. Texels off the face region (not in the atlas) stay 0.
// The triangles of the connected piece of `mesh` that holds most of `c`'s atlas triangles (the
// skin of a head, not its eyes, teeth or lashes), for BakeOptions::on_top. `c` is a
// correspondence of `mesh`.
std::vector<std::uint8_t> skin_triangles(const Mesh& mesh, const Correspondence& c);

// The whole mesh in its own UVs, every triangle (no atlas, no patches: no transfer weight or
// regions), e.g. a deformed target's own normals where the atlas does not reach, or a sculpt's.
// `options.space` is taken as own UVs.
BakedMaps bake_own_uvs(const Mesh& mesh, const FaceTemplate& t, BakeOptions options,
                       const std::string& what);

// The atlas map in the own UVs of UDIM tile `tile`.
map::Map resample_to_own_uvs(const Correspondence& c, const map::Map& atlas_map, int size,
                             int padding, const std::string& what, int tile = k_first_udim);

}  // namespace furrow::mesh
