#include "furrow/opencl/device.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "furrow/error.hpp"
#include "furrow/opencl/cl_error.hpp"

namespace furrow::opencl {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string type_name(cl_device_type type) {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

// OpenCL strings may carry a trailing NUL from the driver.
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back()))))
    s.pop_back();
  return s;
}

// On the error's one line (docs/cli.md "Errors and exit codes"): " 0: CPU name (platform); 1: ...".
std::string device_list(const std::vector<DeviceInfo>& devices) {
  std::string out;
  for (const auto& d : devices)
    out += (out.empty() ? " " : "; ") + std::to_string(d.index) + ": " + d.type + " " + d.name +
           " (" + d.platform_name + ")";
  return out;
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  std::vector<cl::Platform> platforms;
  // With no ICD installed the loader reports CL_PLATFORM_NOT_FOUND_KHR: that is "no devices".
  cl_uint count = 0;
  if (clGetPlatformIDs(0, nullptr, &count) != CL_SUCCESS || count == 0) return out;
  try {
    cl::Platform::get(&platforms);
    for (std::size_t p = 0; p < platforms.size(); ++p) {
      std::vector<cl::Device> devices;
      try {
        platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
      } catch (const cl::Error& e) {
        if (e.err() == CL_DEVICE_NOT_FOUND) continue;
        throw;
      }
      for (auto& device : devices) {
        DeviceInfo info;
        info.index = static_cast<int>(out.size());
        info.platform_index = static_cast<int>(p);
        info.platform_name = trimmed(platforms[p].getInfo<CL_PLATFORM_NAME>());
        info.platform_version = trimmed(platforms[p].getInfo<CL_PLATFORM_VERSION>());
        info.name = trimmed(device.getInfo<CL_DEVICE_NAME>());
        info.vendor = trimmed(device.getInfo<CL_DEVICE_VENDOR>());
        info.driver_version = trimmed(device.getInfo<CL_DRIVER_VERSION>());
        info.device_version = trimmed(device.getInfo<CL_DEVICE_VERSION>());
        info.opencl_c_version = trimmed(device.getInfo<CL_DEVICE_OPENCL_C_VERSION>());
        info.type = type_name(device.getInfo<CL_DEVICE_TYPE>());
        info.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
        info.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
        info.max_allocation = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
        info.local_memory = device.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
        info.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
        const std::string ext = device.getInfo<CL_DEVICE_EXTENSIONS>();
        info.fp16 = ext.find("cl_khr_fp16") != std::string::npos;
        info.fp64 = ext.find("cl_khr_fp64") != std::string::npos;
        info.host_unified_memory = device.getInfo<CL_DEVICE_HOST_UNIFIED_MEMORY>() == CL_TRUE;
        info.device = device;
        out.push_back(std::move(info));
      }
    }
  } catch (const cl::Error& e) {
    rethrow(e, "opencl::list_devices()");
  }
  return out;
}

int select_device(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (devices.empty())
    throw DeviceError(
        "opencl::select_device(): no OpenCL device found; install a driver (on Debian: "
        "pocl-opencl-icd for the CPU, or your GPU vendor's OpenCL ICD)");
  const std::string s = lower(selector);
  if (s.empty()) {
    for (const auto& d : devices)
      if (d.type == "GPU") return d.index;
    for (const auto& d : devices)
      if (d.type == "CPU") return d.index;
    return devices.front().index;
  }
  if (std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const long index = std::strtol(s.c_str(), nullptr, 10);
    if (index >= 0 && index < static_cast<long>(devices.size())) return static_cast<int>(index);
    throw UsageError("opencl::select_device(): device index " + selector +
                     " is out of range; expected 0.." + std::to_string(devices.size() - 1) + ":" +
                     device_list(devices));
  }
  if (s == "cpu" || s == "gpu") {
    for (const auto& d : devices)
      if (lower(d.type) == s) return d.index;
    // A kind the machine lacks (a farm node without its GPU): the device's failure, worth a
    // retry on another node, not a bad command line.
    throw DeviceError("opencl::select_device(): no " + s +
                      " device here; the devices are:" + device_list(devices));
  }
  for (const auto& d : devices)
    if (lower(d.name).find(s) != std::string::npos ||
        lower(d.platform_name).find(s) != std::string::npos)
      return d.index;
  throw UsageError("opencl::select_device(): no device or platform name contains \"" + selector +
                   "\"; expected an index, cpu, gpu or a name among:" + device_list(devices));
}

std::vector<int> select_devices(const std::vector<DeviceInfo>& devices,
                                const std::string& selector) {
  std::vector<int> chosen;
  if (lower(selector) == "all") {
    const auto& pick = devices.at(std::size_t(select_device(devices, "")));
    for (const auto& d : devices)
      if (d.type == pick.type) chosen.push_back(d.index);
  } else {
    std::size_t begin = 0;
    for (;;) {
      const std::size_t comma = selector.find(',', begin);
      const std::string one =
          selector.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
      if (one.empty() && selector.find(',') != std::string::npos)
        throw UsageError("opencl::select_devices(): \"" + selector +
                         "\" has an empty selector; expected selectors separated by commas, "
                         "such as 0,1");
      const int index = select_device(devices, one);
      if (std::find(chosen.begin(), chosen.end(), index) != chosen.end())
        throw UsageError("opencl::select_devices(): \"" + selector + "\" chooses device " +
                         std::to_string(index) + " twice; expected distinct devices");
      chosen.push_back(index);
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
  }
  const auto& first = devices.at(std::size_t(chosen.front()));
  for (int i : chosen) {
    const auto& d = devices.at(std::size_t(i));
    if (d.name != first.name || d.driver_version != first.driver_version)
      throw UsageError("opencl::select_devices(): \"" + selector + "\" chooses device " +
                       std::to_string(first.index) + " (" + first.name + ", driver " +
                       first.driver_version + ") and device " + std::to_string(d.index) + " (" +
                       d.name + ", driver " + d.driver_version +
                       "); expected devices of one kind, so that a frame is the same bytes "
                       "whichever runs it");
  }
  return chosen;
}

std::string device_selector(const std::string& option_value) {
  if (!option_value.empty()) return option_value;
  if (const char* env = std::getenv("FURROW_DEVICE")) return env;
  return "";
}

std::string device_kind(const DeviceInfo& d) {
  return d.platform_name + " | " + d.name + " | " + d.driver_version;
}

}  // namespace furrow::opencl
