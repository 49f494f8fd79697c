#include "furrow/ops/op_options.hpp"

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"

namespace furrow::ops {

namespace {

constexpr auto k_blur_names =
    name_table<BlurAlgorithm>("blur algorithm", {{BlurAlgorithm::direct, "direct"},
                                                 {BlurAlgorithm::box5, "box5"},
                                                 {BlurAlgorithm::automatic, "auto"}});

}  // namespace

const char* to_string(BlurAlgorithm a) {
  return k_blur_names.name(a);
}

BlurAlgorithm blur_algorithm_for(BlurAlgorithm a, float sigma) {
  if (a != BlurAlgorithm::automatic) return a;
  return sigma > kAutoBox5Above ? BlurAlgorithm::box5 : BlurAlgorithm::direct;
}

BlurAlgorithm parse_blur_algorithm(const std::string& text) {
  return k_blur_names.parse<UsageError>(text, "ops::parse_blur_algorithm()");
}

void validate(const Schedule& s) {
  if (s.tile_size < 16 || s.tile_size > 16384)
    throw UsageError("ops::validate(): tile size " + std::to_string(s.tile_size) +
                     " is out of range; expected 16..16384");
  if (s.work_group_size < 0 || s.work_group_size > 1024)
    throw UsageError("ops::validate(): work-group size " + std::to_string(s.work_group_size) +
                     " is out of range; expected 0 (driver's choice) .. 1024");
  const int t = s.texels_per_item;
  if (t != 1 && t != 2 && t != 4 && t != 8 && t != 16)
    throw UsageError("ops::validate(): texels per work-item " + std::to_string(t) +
                     " is not one of 1, 2, 4, 8, 16");
}

std::map<std::string, std::string> provenance(const Numerics& n) {
  return {{"furrow.storage", map::to_string(n.storage)}, {"furrow.blur", to_string(n.blur)}};
}

}  // namespace furrow::ops
