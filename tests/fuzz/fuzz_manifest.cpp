// Fuzz target: batch manifests (JSON) through pipeline::read_manifest (the takes as layered jobs:
// job files, defaults, null merges, names, output folders) and, for each take, take_frames
// (keyframes, curves, fixed weights, a capture's frames on disk).
//
// Beside the input the fuzzer's folder holds a few fixed files that a manifest may name, so that
// inputs reach past "does not exist": empty meshes and landmarks (read_job_layers only checks
// that they exist), a job file naming them, a keyframes file, weight curves and two capture
// frames. The committed seeds (tests/fuzz/seeds/manifest) name them.
#include <filesystem>
#include <fstream>

#include "furrow/pipeline/batch.hpp"
#include "fuzz_input.hpp"

namespace {

void write_fixture(const std::string& name, const char* text) {
  const std::filesystem::path path = std::filesystem::path(furrow::fuzz::fuzz_folder()) / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) std::abort();
}

void write_fixtures() {
  for (const char* empty :
       {"n.obj", "smile.obj", "frown.obj", "t.obj", "lm.json", "cap/f.0001.obj", "cap/f.0003.obj"})
    write_fixture(empty, "");
  write_fixture("k.json", R"({"fps": 24, "interpolation": "smooth", "keyframes": [)"
                          R"({"frame": 1, "weights": {"smile": 0}}, )"
                          R"({"frame": 10, "weights": {"smile": 1, "frown": 0.5}}]})");
  write_fixture("c.csv",
                "Timecode,BlendShapeCount,smile,frown\n"
                "00:00:00:00.000,2,0,0.5\n"
                "00:00:00:01.000,2,0.25,0.5\n"
                "00:00:00:02.000,2,1,0\n");
  write_fixture("job.json", R"({
  "examples": {"neutral": "n.obj", "landmarks": "lm.json",
               "expressions": {"smile": "smile.obj", "frown": "frown.obj"}},
  "target": {"mesh": "t.obj", "landmarks": "lm.json"},
  "sequence": {"keyframes": "k.json"},
  "output": {"folder": "out"}
})");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  furrow::fuzz::lower_input_limits();
  write_fixtures();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return furrow::fuzz::read_as_file(data, size, ".json", [](const std::string& path) {
    const auto manifest = furrow::pipeline::read_manifest(path);
    for (const auto& take : manifest.takes) furrow::pipeline::take_frames(take.job);
  });
}
