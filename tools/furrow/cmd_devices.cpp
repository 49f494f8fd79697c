#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "furrow/opencl/device.hpp"
#include "furrow/ops/tuning_profile.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

namespace {
std::string mib(std::uint64_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}
}  // namespace

int cmd_devices(const Args& args) {
  po::options_description options("furrow devices");
  std::string device;
  options.add_options()("device,d", po::value(&device),
                        "selector to test: index, cpu, gpu or a name substring "
                        "(default: $FURROW_DEVICE, else the first GPU, else the first CPU)");
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm, "furrow devices [--device SEL]",
                  "furrow devices --device cpu"))
    return 0;

  const auto devices = opencl::list_devices();
  const std::string path = ops::profile_path();
  const auto profiles = ops::read_profiles(path);
  const int chosen = opencl::select_device(devices, opencl::device_selector(device));
  int platform = -1;
  for (const auto& d : devices) {
    if (d.platform_index != platform) {
      platform = d.platform_index;
      std::cout << "platform " << platform << ": " << d.platform_name << " (" << d.platform_version
                << ")\n";
    }
    std::cout << (d.index == chosen ? " * " : "   ") << "device " << d.index << ": " << d.name
              << "\n"
              << "       type " << d.type << ", " << d.compute_units << " compute units, "
              << mib(d.global_memory) << " global memory, " << mib(d.max_allocation)
              << " max allocation, " << (d.local_memory >> 10) << " KiB local\n"
              << "       " << d.opencl_c_version << ", device " << d.device_version << ", driver "
              << d.driver_version << "\n"
              << "       fp16 (cl_khr_fp16) " << (d.fp16 ? "yes" : "no") << ", host-unified memory "
              << (d.host_unified_memory ? "yes" : "no") << ", max work-group "
              << d.max_work_group_size << "\n";
    const auto p = ops::find_profile(profiles, ops::DeviceKey::of(d));
    std::cout << "       tuning profile: ";
    if (p.match == ops::ProfileMatch::built_in)
      std::cout << "none (built-in schedule; `furrow tune` measures one)\n";
    else
      std::cout << ops::to_string(p.match) << " (" << path << ", tuned " << p.profile.record.date
                << " at " << p.profile.record.map_size << "): tile " << p.profile.schedule.tile_size
                << ", work-group " << p.profile.schedule.work_group_size << ", texels per item "
                << p.profile.schedule.texels_per_item
                << (p.profile.numerics
                        ? std::string(", numerics ") + map::to_string(p.profile.numerics->storage) +
                              " " + ops::to_string(p.profile.numerics->blur)
                        : std::string())
                << "\n";
  }
  std::cout << "furrow uses device " << chosen << ": " << devices[std::size_t(chosen)].name << "\n";
  return 0;
}

}  // namespace furrow::tools
