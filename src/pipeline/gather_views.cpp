#include "furrow/pipeline/gather_views.hpp"

#include "furrow/error.hpp"

namespace furrow::pipeline {

DeviceTangentFrames device_tangent_frames(const mesh::Mesh& m,
                                          const std::vector<mesh::Tangent>& tangents) {
  if (!m.has_uvs() || !m.has_normals() || tangents.size() != 3 * m.triangles.size())
    throw InternalError(
        "pipeline::device_tangent_space_map(): the mesh has no UVs or normals, or not one "
        "tangent per corner");
  DeviceTangentFrames f;
  f.tangents.resize(tangents.size());
  for (std::size_t i = 0; i < f.tangents.size(); ++i)
    f.tangents[i] = {float(tangents[i][0]), float(tangents[i][1]), float(tangents[i][2]),
                     float(tangents[i][3])};
  f.corner_normal.resize(m.triangle_normals.size());
  for (std::size_t i = 0; i < f.corner_normal.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c)
      f.corner_normal[i][c] = std::uint32_t(m.triangle_normals[i][c]);
  std::vector<mesh::Vec3> unit(m.normals.size());
  for (std::size_t i = 0; i < unit.size(); ++i) unit[i] = mesh::normalized(m.normals[i]);
  f.unit_normals = float_vectors(unit);
  return f;
}

map::Map device_tangent_space_map(const ops::Target& device, const mesh::Mesh& m,
                                  const std::vector<mesh::Tangent>& tangents,
                                  const map::Map& object_normals, mesh::GreenAxis green,
                                  const mesh::TexelBinding& binding) {
  const DeviceTangentFrames f = device_tangent_frames(m, tangents);
  return ops::tangent_space_map(device, gather_view(binding), f.tangents, f.corner_normal,
                                f.unit_normals, object_normals, green == mesh::GreenAxis::y_down);
}

}  // namespace furrow::pipeline
