// Fuzz target: detail files (EXR layers of multi-scale quaternion maps) through
// pipeline::read_detail_maps.
#include "furrow/pipeline/detail_file.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".exr", [](const std::string& path) {
    furrow::pipeline::read_detail_maps(path);
  });
}
