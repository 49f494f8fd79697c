// One OpenCL device made ready for work: its context, an in-order queue with profiling, and
// the program cache. Ops take a Runtime& and never pick devices themselves.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "furrow/opencl/device.hpp"
#include "furrow/opencl/opencl.hpp"
#include "furrow/opencl/program_cache.hpp"

namespace furrow::opencl {

struct RuntimeOptions {
  std::string device;     // a selector (device.hpp); "" = $FURROW_DEVICE, else the default
  std::string cache_dir;  // "" = ProgramCache::default_dir()
  // Separate in-order queues for uploads, kernels and downloads, so that transfers overlap
  // compute: -1 = on devices with their own memory (not CL_DEVICE_HOST_UNIFIED_MEMORY), else
  // 0 (one queue) or 1; $FURROW_SEPARATE_QUEUES=0/1 overrides the automatic choice.
  int separate_queues = -1;
};

// What a command does, so that it goes on the queue for it.
enum class QueueRole { upload, compute, download };

class Runtime {
 public:
  explicit Runtime(const RuntimeOptions& options = {});
  // A runtime on a given device of list_devices().
  Runtime(const DeviceInfo& device, const std::string& cache_dir = "", int separate_queues = -1);

  const DeviceInfo& info() const { return m_info; }
  const cl::Context& context() const { return m_context; }
  const cl::Device& device() const { return m_info.device; }
  // The compute queue; queue(role) the one for uploads, kernels or downloads (all the same
  // queue unless separate_queues()).
  cl::CommandQueue& queue() { return m_queue; }
  cl::CommandQueue& queue(QueueRole role);
  bool separate_queues() const { return m_upload() != nullptr; }
  // Flushes every queue, so that enqueued commands start.
  void flush();
  ProgramCache& programs() { return *m_programs; }

  // A kernel of kernels/<program> built with `options`. Kernel objects are cached: PoCL
  // prepares a kernel's work-group function per kernel object and local size, so a fresh
  // object per launch costs milliseconds. Each thread gets its own objects, since setArg on a
  // shared kernel from two threads (two graphs running at once) would mix their arguments.
  cl::Kernel kernel(const std::string& program, const std::string& kernel_name,
                    const std::string& options = "");

 private:
  void init(const std::string& cache_dir, int separate_queues);
  DeviceInfo m_info;
  cl::Context m_context;
  cl::CommandQueue m_queue, m_upload, m_download;
  std::unique_ptr<ProgramCache> m_programs;
  std::mutex m_kernels_mutex;
  std::map<std::string, cl::Kernel> m_kernels;  // by thread, program, options, kernel name
};

}  // namespace furrow::opencl
