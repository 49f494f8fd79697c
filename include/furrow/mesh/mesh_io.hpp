// Reading and writing meshes: OBJ (tinyobjloader), PLY and OFF (CGAL's readers), binary glTF
// 2.0 (tinygltf). The format comes from the file name's extension.
//
// Every failure is an InputError naming the file and, where the reader knows it, the line or
// byte offset; a reader never crashes on a malformed file.
#pragma once

#include <string>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

enum class MeshFormat { obj, ply, off, glb };

// From the extension (case-insensitive); throws InputError naming the file otherwise.
MeshFormat mesh_format_of(const std::string& path);

Mesh read_mesh(const std::string& path);

// OBJ with v, vt, vn and f (triangles); written to a temporary name and renamed into place.
// `header` lines are written as comments first.
void write_obj(const std::string& path, const Mesh& mesh, const std::string& header = "");

// The individual readers (read_mesh dispatches to them).
Mesh read_obj(const std::string& path);
Mesh read_ply_or_off(const std::string& path, MeshFormat format);
Mesh read_glb(const std::string& path);

}  // namespace furrow::mesh
