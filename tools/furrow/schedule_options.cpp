#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void DeviceOptions::add_to(po::options_description& options) {
  options.add_options()  //
      ("device,d", po::value(&device), "OpenCL device: index, cpu, gpu or a name substring")  //
      ("storage", po::value(&storage)->default_value(storage),
       "numerics: map storage precision, float or half")  //
      ("blur", po::value(&blur)->default_value(blur), "numerics: blur algorithm (direct)")  //
      ("tile-size", po::value(&schedule.tile_size)->default_value(schedule.tile_size),
       "schedule: tile size in texels")  //
      ("work-group", po::value(&schedule.work_group_size)->default_value(schedule.work_group_size),
       "schedule: work-group size (0: the driver's choice)")  //
      ("texels-per-item",
       po::value(&schedule.texels_per_item)->default_value(schedule.texels_per_item),
       "schedule: texels per work-item (1, 2, 4, 8, 16)");
}

ops::Numerics DeviceOptions::numerics() const {
  ops::validate(schedule);
  return ops::Numerics{map::parse_precision(storage), ops::parse_blur_algorithm(blur)};
}

}  // namespace furrow::tools
