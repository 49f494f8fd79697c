// Fuzz target: keyframe files (JSON) for an example set of three expressions.
#include "furrow/pipeline/sequence.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".json", [](const std::string& path) {
    furrow::pipeline::read_keyframes(path, {"smile", "browDown_L", "jawOpen"});
  });
}
