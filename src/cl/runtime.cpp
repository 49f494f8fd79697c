#include "furrow/cl/runtime.hpp"

#include "furrow/cl/cl_error.hpp"

namespace furrow::cl {

Runtime::Runtime(const RuntimeOptions& options) {
  const auto devices = list_devices();
  m_info =
      devices[static_cast<std::size_t>(select_device(devices, device_selector(options.device)))];
  init(options.cache_dir);
}

Runtime::Runtime(const DeviceInfo& device, const std::string& cache_dir) : m_info(device) {
  init(cache_dir);
}

void Runtime::init(const std::string& cache_dir) {
  try {
    m_context = ::cl::Context(m_info.device);
    m_queue = ::cl::CommandQueue(m_context, m_info.device, CL_QUEUE_PROFILING_ENABLE);
  } catch (const ::cl::Error& e) {
    rethrow(e, "cl::Runtime::Runtime()");
  }
  m_programs = std::make_unique<ProgramCache>(m_context, m_info.device, cache_dir);
}

::cl::Kernel Runtime::kernel(const std::string& program, const std::string& kernel_name,
                             const std::string& options) {
  const std::string key = program + "\n" + options + "\n" + kernel_name;
  if (auto it = m_kernels.find(key); it != m_kernels.end()) return it->second;
  ::cl::Program built = m_programs->get(program, options);
  try {
    return m_kernels.emplace(key, ::cl::Kernel(built, kernel_name.c_str())).first->second;
  } catch (const ::cl::Error& e) {
    throw ClError("cl::Runtime::kernel()", "clCreateKernel(" + kernel_name + " in " + program + ")",
                  e.err());
  }
}

}  // namespace furrow::cl
