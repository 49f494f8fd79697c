// Fuzz target: binary glTF 2.0 through mesh::read_mesh (tinygltf, furrow's accessor and node
// checks).
#include "furrow/mesh/mesh_io.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".glb",
                                    [](const std::string& path) { furrow::mesh::read_mesh(path); });
}
