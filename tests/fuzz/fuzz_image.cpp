// Fuzz target: PNG and JPEG maps through map::read_image (the format from the magic bytes).
#include "furrow/map/image_io.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".png", [](const std::string& path) {
    furrow::map::read_image(path, furrow::map::Encoding::normal);
  });
}
