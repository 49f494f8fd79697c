#include "furrow/opencl/runtime.hpp"

#include "furrow/opencl/cl_error.hpp"

#include <cstdlib>
#include <sstream>
#include <thread>

namespace furrow::opencl {

Runtime::Runtime(const RuntimeOptions& options) {
  const auto devices = list_devices();
  m_info =
      devices[static_cast<std::size_t>(select_device(devices, device_selector(options.device)))];
  init(options.cache_dir, options.separate_queues);
}

Runtime::Runtime(const DeviceInfo& device, const std::string& cache_dir, int separate_queues)
    : m_info(device) {
  init(cache_dir, separate_queues);
}

void Runtime::init(const std::string& cache_dir, int separate_queues) {
  if (separate_queues < 0) {
    separate_queues = m_info.host_unified_memory ? 0 : 1;
    if (const char* env = std::getenv("FURROW_SEPARATE_QUEUES"); env && *env)
      separate_queues = std::string(env) == "1" ? 1 : 0;
  }
  try {
    m_context = cl::Context(m_info.device);
    m_queue = cl::CommandQueue(m_context, m_info.device, CL_QUEUE_PROFILING_ENABLE);
    if (separate_queues) {
      m_upload = cl::CommandQueue(m_context, m_info.device, CL_QUEUE_PROFILING_ENABLE);
      m_download = cl::CommandQueue(m_context, m_info.device, CL_QUEUE_PROFILING_ENABLE);
    }
  } catch (const cl::Error& e) {
    rethrow(e, "opencl::Runtime::Runtime()");
  }
  m_programs = std::make_unique<ProgramCache>(m_context, m_info.device, cache_dir);
}

cl::CommandQueue& Runtime::queue(QueueRole role) {
  if (!separate_queues() || role == QueueRole::compute) return m_queue;
  return role == QueueRole::upload ? m_upload : m_download;
}

void Runtime::flush() {
  m_queue.flush();
  if (separate_queues()) {
    m_upload.flush();
    m_download.flush();
  }
}

cl::Kernel Runtime::kernel(const std::string& program, const std::string& kernel_name,
                           const std::string& options) {
  std::ostringstream thread;
  thread << std::this_thread::get_id();
  const std::string key = thread.str() + "\n" + program + "\n" + options + "\n" + kernel_name;
  {
    std::lock_guard<std::mutex> lock(m_kernels_mutex);
    if (auto it = m_kernels.find(key); it != m_kernels.end()) return it->second;
  }
  cl::Program built = m_programs->get(program, options);
  try {
    cl::Kernel k(built, kernel_name.c_str());
    std::lock_guard<std::mutex> lock(m_kernels_mutex);
    return m_kernels.emplace(key, k).first->second;
  } catch (const cl::Error& e) {
    throw ClError("opencl::Runtime::kernel()",
                  "clCreateKernel(" + kernel_name + " in " + program + ")", e.err());
  }
}

}  // namespace furrow::opencl
