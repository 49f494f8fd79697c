// Fuzz target: job files (JSON) through pipeline::read_job and its validation against the default
// template.
#include "furrow/mesh/face_template.hpp"
#include "furrow/pipeline/job.hpp"
#include "fuzz_input.hpp"
FURROW_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".json", [](const std::string& path) {
    furrow::pipeline::validate(furrow::pipeline::read_job(path),
                               furrow::mesh::default_face_template());
  });
}
