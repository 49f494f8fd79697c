// A PLY header checked before CGAL's reader sees the file (private to the mesh layer): CGAL
// crashed on a property line before any element, and reserved memory for whatever count an
// element declared (10^12 vertices in a tiny file took all memory). Every element's count must
// be a number, at most 2^32 - 1 (furrow's indices are 32-bit), and its rows must fit in the bytes
// the file has after its header at the fewest bytes a row can take; and every list's length, in
// the body, must fit in the bytes left and the mesh_elements limit.
#pragma once

#include <string>

namespace furrow::mesh::detail {

// Throws InputError naming the file, the line or the element, and what was expected.
void check_ply_header(const std::string& path);

}  // namespace furrow::mesh::detail
