#include "furrow/pipeline/gather_views.hpp"

#include "furrow/error.hpp"

namespace furrow::pipeline {

map::Map device_tangent_space_map(const ops::Target& device, const mesh::Mesh& m,
                                  const std::vector<mesh::Tangent>& tangents,
                                  const map::Map& object_normals, mesh::GreenAxis green,
                                  const mesh::TexelBinding& binding) {
  if (!m.has_uvs() || !m.has_normals() || tangents.size() != 3 * m.triangles.size())
    throw InternalError(
        "pipeline::device_tangent_space_map(): the mesh has no UVs or normals, or not one "
        "tangent per corner");
  std::vector<std::array<float, 4>> t(tangents.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    t[i] = {float(tangents[i][0]), float(tangents[i][1]), float(tangents[i][2]),
            float(tangents[i][3])};
  std::vector<std::array<std::uint32_t, 3>> corner_normal(m.triangle_normals.size());
  for (std::size_t i = 0; i < corner_normal.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c)
      corner_normal[i][c] = std::uint32_t(m.triangle_normals[i][c]);
  std::vector<mesh::Vec3> unit(m.normals.size());
  for (std::size_t i = 0; i < unit.size(); ++i) unit[i] = mesh::normalized(m.normals[i]);
  return ops::tangent_space_map(device, gather_view(binding), t, corner_normal, float_vectors(unit),
                                object_normals, green == mesh::GreenAxis::y_down);
}

}  // namespace furrow::pipeline
