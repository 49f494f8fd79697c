// Fuzz target: correspondence files (JSON) through mesh::read_correspondence, for a 7 x 7 plane
// in the tests' 3 x 3 grid template (make_fuzz_seeds writes its real correspondence as the seed).
#include "furrow/mesh/correspondence.hpp"
#include "fuzz_input.hpp"
#include "mesh_fixtures.hpp"

FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const furrow::mesh::Mesh plane = furrow::test::plane_grid(6);
  static const furrow::mesh::FaceTemplate t = furrow::test::grid_template();
  return furrow::fuzz::read_as_file(data, size, ".json", [](const std::string& path) {
    furrow::mesh::read_correspondence(path, plane, t);
  });
}
