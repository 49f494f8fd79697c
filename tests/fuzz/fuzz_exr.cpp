// Fuzz target: EXR maps: the header as `furrow info` describes it, then every layer read.
#include "furrow/map/exr_io.hpp"
#include "furrow/map/map_info.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".exr", [](const std::string& path) {
    furrow::map::format_map_info(furrow::map::inspect_map(path));
    furrow::map::read_exr_layers(path, furrow::map::list_exr_layers(path));
  });
}
