// Fuzz target: landmark JSON against the default face template.
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".json", [](const std::string& path) {
    furrow::mesh::read_landmarks(path, furrow::mesh::default_face_template());
  });
}
