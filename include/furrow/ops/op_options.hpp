// The uniform tail of every op's arguments (ARCHITECTURE.md, after Halide): the numerics,
// which change results and are recorded in outputs, and the schedule, which never changes
// results beyond float rounding. Both are passed in, never constants inside an op.
#pragma once

#include <map>
#include <string>

#include "furrow/map/map.hpp"

namespace furrow::ops {

enum class BlurAlgorithm {
  direct,     // the separable convolution itself, radius ceil(3 sigma): the exact reference
  box5,       // five box passes per axis (running sums): cost independent of sigma, within the
              // bound of direct stated in README.md (shown by tests/test_blur_box5.cpp)
  automatic,  // "auto", the default: direct up to kAutoBox5Above, box5 above it, where the
              // direct blur's cost, growing with its radius, passes box5's constant one
};
const char* to_string(BlurAlgorithm a);
BlurAlgorithm parse_blur_algorithm(const std::string& text);

// The sigma (texels) above which `automatic` runs box5: measured on PoCL's CPU device at 2048 and
// 4096 texels, direct costs 0.7x box5 at sigma 16 and 1.9x at 32 (README, Benchmarks).
constexpr float kAutoBox5Above = 16.0f;
// The algorithm that runs for `sigma`: `a` itself, or what `automatic` picks.
BlurAlgorithm blur_algorithm_for(BlurAlgorithm a, float sigma);

struct Numerics {
  map::Precision storage = map::Precision::f32;  // device maps: float, or half via vload_half
  BlurAlgorithm blur = BlurAlgorithm::automatic;
};

struct Schedule {
  int tile_size = 2048;      // texels a side of a tile (its core); halos are added on top
  int work_group_size = 64;  // work-items per group along x (0: the driver's choice)
  int texels_per_item = 4;   // texels one work-item produces along x (1, 2, 4, 8 or 16)
};

// Checks the schedule; throws UsageError naming the bad value.
void validate(const Schedule& schedule);

// The numerics as EXR provenance attributes ("furrow.storage", "furrow.blur").
std::map<std::string, std::string> provenance(const Numerics& numerics);

}  // namespace furrow::ops
