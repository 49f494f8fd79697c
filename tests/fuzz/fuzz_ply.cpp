// Fuzz target: PLY meshes through mesh::read_mesh (furrow's header check, then CGAL's reader).
#include "furrow/mesh/mesh_io.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".ply",
                                    [](const std::string& path) { furrow::mesh::read_mesh(path); });
}
