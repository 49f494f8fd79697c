// Fuzz target: face template JSON (its regions, landmarks and patches, validated).
#include "furrow/mesh/face_template.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(
      data, size, ".json", [](const std::string& path) { furrow::mesh::read_face_template(path); });
}
