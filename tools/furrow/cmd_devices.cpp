#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "furrow/opencl/device.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "results.hpp"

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
  bool json = false;
  options.add_options()  //
      ("device,d", po::value(&device),
       "selector to test: index, cpu, gpu or a name substring "
       "(default: $FURROW_DEVICE, else the first GPU, else the first CPU)")  //
      ("json", po::bool_switch(&json), "print one JSON document (docs/cli.md) on stdout");
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm, "furrow devices [--device SEL] [--json]",
                  "furrow devices --device cpu"))
    return 0;
  results().use_json(json);
  std::ostringstream out;
  nlohmann::json list = nlohmann::json::array();

  const auto devices = opencl::list_devices();
  const std::string path = ops::profile_path();
  const auto profiles = ops::read_profiles(path);
  const int chosen = opencl::select_device(devices, opencl::device_selector(device));
  int platform = -1;
  for (const auto& d : devices) {
    if (d.platform_index != platform) {
      platform = d.platform_index;
      out << "platform " << platform << ": " << d.platform_name << " (" << d.platform_version
          << ")\n";
    }
    out << (d.index == chosen ? " * " : "   ") << "device " << d.index << ": " << d.name << "\n"
        << "       type " << d.type << ", " << d.compute_units << " compute units, "
        << mib(d.global_memory) << " global memory, " << mib(d.max_allocation)
        << " max allocation, " << (d.local_memory >> 10) << " KiB local\n"
        << "       " << d.opencl_c_version << ", device " << d.device_version << ", driver "
        << d.driver_version << "\n"
        << "       fp16 (cl_khr_fp16) " << (d.fp16 ? "yes" : "no") << ", host-unified memory "
        << (d.host_unified_memory ? "yes" : "no") << ", max work-group " << d.max_work_group_size
        << "\n";
    const auto p = ops::find_profile(profiles, ops::DeviceKey::of(d));
    nlohmann::json entry = {{"index", d.index},
                            {"platform_index", d.platform_index},
                            {"platform", d.platform_name},
                            {"platform_version", d.platform_version},
                            {"name", d.name},
                            {"vendor", d.vendor},
                            {"type", d.type},
                            {"compute_units", d.compute_units},
                            {"global_memory_bytes", d.global_memory},
                            {"max_allocation_bytes", d.max_allocation},
                            {"local_memory_bytes", d.local_memory},
                            {"max_work_group_size", d.max_work_group_size},
                            {"opencl_c_version", d.opencl_c_version},
                            {"device_version", d.device_version},
                            {"driver_version", d.driver_version},
                            {"fp16", d.fp16},
                            {"host_unified_memory", d.host_unified_memory},
                            {"chosen", d.index == chosen},
                            {"tuning_profile", ops::to_string(p.match)}};
    if (p.match != ops::ProfileMatch::built_in)
      entry["profile"] = {{"path", path},
                          {"date", p.profile.record.date},
                          {"map_size", p.profile.record.map_size},
                          {"tile_size", p.profile.schedule.tile_size},
                          {"work_group_size", p.profile.schedule.work_group_size},
                          {"texels_per_item", p.profile.schedule.texels_per_item}};
    list.push_back(entry);
    out << "       tuning profile: ";
    if (p.match == ops::ProfileMatch::built_in)
      out << "none (built-in schedule; `furrow tune` measures one)\n";
    else
      out << ops::to_string(p.match) << " (" << path << ", tuned " << p.profile.record.date
          << " at " << p.profile.record.map_size << "): tile " << p.profile.schedule.tile_size
          << ", work-group " << p.profile.schedule.work_group_size << ", texels per item "
          << p.profile.schedule.texels_per_item
          << (p.profile.numerics
                  ? std::string(", numerics ") + map::to_string(p.profile.numerics->storage) + " " +
                        ops::to_string(p.profile.numerics->blur)
                  : std::string())
          << "\n";
  }
  out << "furrow uses device " << chosen << ": " << devices[std::size_t(chosen)].name << "\n";
  results().text(out.str());
  results().set("devices", list);
  results().set("chosen", chosen);
  return 0;
}

}  // namespace furrow::tools
