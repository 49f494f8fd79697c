// The --template option shared by the mesh commands: a template file, or the built-in face68.
#pragma once

#include <string>

#include "furrow/mesh/face_template.hpp"

namespace furrow::tools {

inline mesh::FaceTemplate load_template(const std::string& path) {
  return path.empty() ? mesh::default_face_template() : mesh::read_face_template(path);
}

}  // namespace furrow::tools
