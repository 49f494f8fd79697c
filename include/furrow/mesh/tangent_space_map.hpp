// Object-space normal maps in a mesh's own UVs -> tangent-space normal maps under MikkTSpace
// frames (mikktspace.hpp), for renderers that take normal maps relative to the surface (most
// game engines and DCC tools): the inverse of the standard per-pixel decoding, so that the
// map, applied to the same mesh with the same normals, gives back the object-space normals.
#pragma once

#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "furrow/mesh/texel_binding.hpp"

namespace furrow::mesh {

enum class GreenAxis { y_up, y_down };  // "Y+" (OpenGL, Blender, glTF), "Y-" (DirectX, Unreal)
GreenAxis parse_green_axis(const std::string& text);  // "y+" / "y-" (any case); InputError else

// `object_normals`: 3 or more channels, unit normals in the mesh's object space, laid out in
// its own UVs (furrow transfer's normal.exr). `mesh`: UVs and the per-corner normals the
// renderer will shade with; `tangents`: mikktspace_tangents(mesh). Returns 4 channels: the
// tangent-space normal (x y z, z out of the surface) and coverage; texels no triangle covers
// are (0, 0, 1) after `padding` texels grown outward (a grown texel: its covered neighbours'
// normalized mean, unit as the covered ones are). `on_top`: triangles drawn last, where
// pieces share UV space (BakeOptions::on_top). `tile`: the UDIM tile the maps are of.
map::Map tangent_space_map(const Mesh& mesh, const std::vector<Tangent>& tangents,
                           const map::Map& object_normals, GreenAxis green, int padding,
                           const std::string& what,
                           const std::vector<std::uint8_t>* on_top = nullptr,
                           int tile = k_first_udim);

// The same through `binding` instead of rasterizing: mesh::bind_own_uvs of this mesh's topology
// at the map's size with the same `on_top` (a take's frames share it, TransferSetup::Binding);
// its padding is the map's. Equal to the above to the float weights' rounding.
map::Map tangent_space_map(const Mesh& mesh, const std::vector<Tangent>& tangents,
                           const map::Map& object_normals, GreenAxis green,
                           const TexelBinding& binding, const std::string& what);

// The decoding a renderer does (the inverse of the above), for tests and previews: the
// object-space normal at barycentric `l` of triangle `t` from tangent-space value `ts`.
Vec3 decode_tangent_space(const Mesh& mesh, const std::vector<Tangent>& tangents, std::size_t t,
                          const std::array<double, 3>& l, const Vec3& ts, GreenAxis green);

}  // namespace furrow::mesh
