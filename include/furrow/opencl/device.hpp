// Listing OpenCL devices and choosing one.
//
// A device selector (from --device, else the FURROW_DEVICE variable) is one of:
//   ""          the default: the first GPU, else the first CPU, else the first device;
//   "3"         an index into list_devices();
//   "cpu"/"gpu" the first device of that type;
//   any text    the first device whose platform or device name contains it (case-insensitive).
// Where several devices may be chosen (select_devices), a selector is also a comma-separated
// list of those ("0,1"), or "all": every device of the type the default picks (every GPU, else
// every CPU).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "furrow/opencl/opencl.hpp"

namespace furrow::opencl {

struct DeviceInfo {
  int index = 0;  // position in list_devices(), the number --device takes
  int platform_index = 0;
  std::string platform_name, platform_version;
  std::string name, vendor, driver_version, device_version, opencl_c_version;
  std::string type;  // "GPU", "CPU", "accelerator", "other"
  unsigned compute_units = 0;
  std::uint64_t global_memory = 0;  // bytes
  std::uint64_t max_allocation = 0;
  std::uint64_t local_memory = 0;
  std::size_t max_work_group_size = 0;
  bool fp16 = false;                 // cl_khr_fp16 (half arithmetic; half storage works anyway)
  bool fp64 = false;                 // cl_khr_fp64 (double arithmetic: the gathers use it)
  bool host_unified_memory = false;  // CL_DEVICE_HOST_UNIFIED_MEMORY: map, don't copy
  cl::Device device;
};

// Every device of every platform; empty when no OpenCL platform is installed.
std::vector<DeviceInfo> list_devices();

// The kind of device as results depend on it (the setup cache's and the frames' fingerprints):
// its platform, name and driver version, e.g. "Portable Computing Language | pthread-... | 3.1".
std::string device_kind(const DeviceInfo& device);

// The index chosen by `selector` (see above). Throws UsageError naming the selector and the
// devices there are when nothing matches, DeviceError when there is no device at all.
int select_device(const std::vector<DeviceInfo>& devices, const std::string& selector);

// The distinct indices chosen by a list of selectors or "all" (see above), in the order given.
// The devices must be of one kind (the same device name and driver), so that a frame is the
// same bytes whichever of them runs it: a UsageError names the two that differ, as it does a
// device chosen twice.
std::vector<int> select_devices(const std::vector<DeviceInfo>& devices,
                                const std::string& selector);

// The option's value when given, else $FURROW_DEVICE, else "".
std::string device_selector(const std::string& option_value);

}  // namespace furrow::opencl
