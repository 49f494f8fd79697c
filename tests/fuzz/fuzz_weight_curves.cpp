// Fuzz target: weight-curve CSV (Live Link Face style) for an example set of three expressions.
#include "furrow/pipeline/sequence.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".csv", [](const std::string& path) {
    furrow::pipeline::read_weight_curves(path, {"smile", "browDown_L", "jawOpen"});
  });
}
