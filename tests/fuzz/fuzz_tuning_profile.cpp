// Fuzz target: tuning profiles (JSON) through ops::read_profiles.
#include "furrow/ops/tuning_profile.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(
      data, size, ".json", [](const std::string& path) { furrow::ops::read_profiles(path); });
}
