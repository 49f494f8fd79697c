// The uniform tail of every op's arguments (docs/architecture.md "An op's arguments", after
// Halide): the numerics, which change results and are recorded in outputs, and the schedule,
// which never changes results beyond float rounding. Both are passed in, never constants inside
// an op.
#pragma once

#include <map>
#include <string>

#include "furrow/map/map.hpp"

namespace furrow::ops {

enum class BlurAlgorithm {
  direct,     // the separable convolution itself, radius ceil(3 sigma): the exact reference
  box5,       // five box passes per axis (running sums): cost independent of sigma, within the
              // bound of direct stated in README.md (shown by tests/test_blur_box5.cpp)
  automatic,  // "auto", the default: direct up to kAutoBox5Above, box5 above it
};
const char* to_string(BlurAlgorithm a);
BlurAlgorithm parse_blur_algorithm(const std::string& text);

// The sigma (texels) above which `automatic` runs box5. Up to it the exact blur is affordable
// (at 4096 texels on PoCL's CPU device, direct at sigma 16 costs 1.8x its sigma 8 and 2.4x
// box5); above it the direct blur's cost grows with its radius (sigma 64: 14x box5) while
// box5's stays flat (README, Benchmarks), within its bound of README, Numerics.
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
