// Fuzz target: name maps (JSON: curve column -> expressions and scales).
#include "furrow/pipeline/sequence.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(
      data, size, ".json", [](const std::string& path) { furrow::pipeline::read_name_map(path); });
}
