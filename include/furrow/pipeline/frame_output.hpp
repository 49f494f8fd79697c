// The files of one transferred frame, in the target's own topology and UV layout: the normal
// map in object space (half EXR), the same in tangent space for the deformed mesh under
// MikkTSpace frames (half EXR), the deformed mesh (OBJ with the target's UVs and the normals
// the tangent space was made with), and optional PNG previews. Every file is written to a
// temporary name and renamed into place.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

struct FrameOutputOptions {
  bool tangent_space = true;
  mesh::GreenAxis green = mesh::GreenAxis::y_up;
  bool previews = false;  // shaded.png (the normal map under a light) and normal_ts.png
  int padding = 4;
  std::map<std::string, std::string> attributes;  // provenance added to the EXR headers
};

// `frame` >= 0: names carry it, zero-padded to 4 (normal.0001.exr, normal_ts.0001.exr,
// mesh.0001.obj, shaded.0001.png); < 0: normal.exr, normal_ts.exr, mesh.obj, shaded.png. Returns
// the paths written. Throws OutputError naming the file when one cannot be written.
// `skin`: per target triangle, drawn last in the tangent-space map (TransferSetup::skin).
std::vector<std::string> write_frame(const std::string& dir, int frame, const mesh::Mesh& target,
                                     const TransferResult& result,
                                     const FrameOutputOptions& options,
                                     const std::vector<std::uint8_t>* skin = nullptr);

// The deformed target as written: its positions, smooth per-vertex normals, its UVs.
mesh::Mesh deformed_mesh(const mesh::Mesh& target, const std::vector<mesh::Vec3>& positions);

}  // namespace furrow::pipeline
