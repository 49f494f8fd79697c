// The mesh layer's texel bindings as the ops layer's gather tables (ops/gather.hpp): views of the
// same arrays, no copy; and the frame's tangent-space map encoded on the device through them.
#pragma once

#include <array>
#include <vector>

#include "furrow/mesh/mikktspace.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "furrow/ops/gather.hpp"

namespace furrow::pipeline {

inline ops::PadView pad_view(const mesh::PadPlan& p) {
  return {&p.texel, &p.begin, &p.source, &p.round};
}

inline ops::GatherView gather_view(const mesh::TexelBinding& b) {
  return {b.size, &b.texel, &b.triangle, &b.corner, &b.weight, pad_view(b.pad)};
}

inline ops::ResampleView resample_view(const mesh::ResampleTable& t) {
  return {t.size, t.atlas_width, t.atlas_height, &t.texel, &t.tap, &t.fraction, pad_view(t.pad)};
}

// Vectors as the device takes them: float.
inline std::vector<std::array<float, 3>> float_vectors(const std::vector<mesh::Vec3>& v) {
  std::vector<std::array<float, 3>> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = {float(v[i][0]), float(v[i][1]), float(v[i][2])};
  return out;
}

// What ops::tangent_space_map reads of a mesh and its MikkTSpace tangents (one per corner): the
// tangents as floats, per triangle its corners' normal indices, the unit normals as floats.
// InternalError where the mesh has no UVs or normals, or not one tangent per corner.
struct DeviceTangentFrames {
  std::vector<std::array<float, 4>> tangents;
  std::vector<std::array<std::uint32_t, 3>> corner_normal;
  std::vector<std::array<float, 3>> unit_normals;
};
DeviceTangentFrames device_tangent_frames(const mesh::Mesh& m,
                                          const std::vector<mesh::Tangent>& tangents);

// mesh::tangent_space_map(m, tangents, object_normals, green, binding) on the device
// (ops::tangent_space_map): m's tangents and unit normals as floats, the gather there.
map::Map device_tangent_space_map(const ops::Target& device, const mesh::Mesh& m,
                                  const std::vector<mesh::Tangent>& tangents,
                                  const map::Map& object_normals, mesh::GreenAxis green,
                                  const mesh::TexelBinding& binding);

}  // namespace furrow::pipeline
