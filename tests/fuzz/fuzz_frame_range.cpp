// Fuzz target: frame ranges ("1-100x2,150") through pipeline::parse_frame_range.
#include "furrow/pipeline/sequence.hpp"
#include "fuzz_input.hpp"

FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    furrow::pipeline::parse_frame_range(furrow::fuzz::as_text(data, size), "--frames");
  } catch (const furrow::InputError&) {
  }
  return 0;
}
