// What a bake of a mesh into a map needs that the mesh's motion does not change, computed once
// per layout (docs/method.md 4.2): per covered texel the triangle drawn there and its
// barycentric weights, the padding's plan, and for the own-UV outputs the atlas texels each
// own texel samples. A frame's bake is then a gather of its vertex normals, and its resampling
// into the own UVs a gather of the atlas map: no rasterizing, no correspondence per frame.
//
// The gathers give what mesh::bake and mesh::resample_to_own_uvs give on the moved mesh, to the
// rounding of the weights, which are stored as float (tests: within 1e-4 degrees).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/udim.hpp"

namespace furrow::mesh {

// A padding plan: raster::pad's rounds in order; padded texel k takes the mean of the texels
// source[begin[k] .. begin[k + 1]). Round r pads texels round[r] .. round[r + 1]: a round reads
// only texels covered or padded before it, so its texels may be padded all at once (the
// device's gathers, ops/gather.hpp).
struct PadPlan {
  std::vector<std::uint32_t> texel, begin, source, round;
};

struct TexelBinding {
  int size = 0, padding = 0;
  std::vector<std::uint32_t> texel;                  // covered texels (y size + x), increasing
  std::vector<std::uint32_t> triangle;               // per covered texel: the triangle drawn there
  std::vector<std::array<std::uint32_t, 3>> corner;  // and its vertices
  std::vector<std::array<float, 3>> weight;          // and their barycentric weights
  PadPlan pad;
  std::size_t bytes() const;
};

// As mesh::bake(c, ..., BakeSpace::atlas) draws c.mesh: its triangles in the atlas, in order.
TexelBinding bind_atlas(const Correspondence& c, int size, int padding);
// As mesh::bake_own_uvs draws `m`: every triangle in its own UVs, those marked `on_top` last,
// into the map of UDIM tile `tile` (mesh/udim.hpp).
TexelBinding bind_own_uvs(const Mesh& m, int size, int padding,
                          const std::vector<std::uint8_t>* on_top = nullptr,
                          int tile = k_first_udim);

// bake's normal map (3 channels, unit, padded) from the bound mesh's vertex normals.
map::Map gather_normals(const TexelBinding& b, const std::vector<Vec3>& vertex_normals);
// A per-vertex field (bake's transfer and region weights, VertexFields) interpolated over the
// bound texels and padded, as bake gives it (1 channel).
map::Map gather_field(const TexelBinding& b, const std::vector<float>& field);
// bake's support: 1 on the covered texels, 0 elsewhere (padding included).
map::Map coverage(const TexelBinding& b);

// mesh::resample_to_own_uvs as a table: per own texel that an atlas triangle covers, the four
// atlas texels of its bilinear sample and their fractions; a tap that shows another place of
// the face (across the atlas's chart edges) is replaced by a near one of the same sample, as
// resample_to_own_uvs decides (src/mesh/atlas_taps.hpp).
struct ResampleTable {
  int size = 0, atlas_width = 0, atlas_height = 0;
  std::vector<std::uint32_t> texel;
  std::vector<std::array<std::uint32_t, 4>> tap;  // (x0, y0), (x1, y0), (x0, y1), (x1, y1)
  std::vector<std::array<float, 2>> fraction;     // fx, fy
  PadPlan pad;
  std::size_t bytes() const;
};
ResampleTable bind_resample(const Correspondence& c, int size, int atlas_width, int atlas_height,
                            int padding, int tile = k_first_udim);
// The tables of several UDIM tiles, in the order given: the same tables, the atlas drawn once.
std::vector<ResampleTable> bind_resample(const Correspondence& c, const std::vector<int>& tiles,
                                         int size, int atlas_width, int atlas_height, int padding);
// The atlas map (atlas_width x atlas_height, any channels) in the own UVs (size x size).
map::Map resample(const ResampleTable& t, const map::Map& atlas_map);

// A frame in the own UVs (ops::own_uv_frame's on the device): `rotation` holds the details'
// rotation resampled from the atlas (ops::weighted_rotation, 4 channels; zero where the atlas
// does not reach), `own` the own bake's (n, support). Each texel becomes the own normal turned
// by its rotation made unit, or the own normal as it is where there is none (an empty
// `rotation`: none anywhere, as ops::rotate_own_normals takes it), with the own support. Turning
// the own shading, rather than resampling the atlas's turned normals, keeps the large scale exact
// where two sides of a fold lie close (docs/method.md 4.2). Both maps float; the result in
// `rotation`.
void rotate_own_normals(map::Map& rotation, const map::Map& own);

// The input mesh's normals carried to the working vertices of `c`, as correspond_like makes
// them: per working vertex the normalized weighted sum of its input vertices' normals.
std::vector<Vec3> working_normals(const Correspondence& c, const std::vector<Vec3>& input_normals);

}  // namespace furrow::mesh
