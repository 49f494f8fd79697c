// Built OpenCL programs, cached per context in memory and on disk as device binaries.
//
// The disk key is the device name, its platform and driver versions, a hash of the source, the
// build options and furrow's version: a second process with the same key loads the binary and
// compiles nothing (stats().compiled stays 0). The folder is $FURROW_CACHE_DIR, else
// $XDG_CACHE_HOME/furrow/programs, else ~/.cache/furrow/programs; FURROW_CACHE_DIR=off turns the
// disk cache off. A corrupt or foreign cache file is ignored and rewritten, never trusted.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <string>

#include "furrow/opencl/opencl.hpp"

namespace furrow::opencl {

struct ProgramCacheStats {
  std::size_t memory_hits = 0;  // already built in this process
  std::size_t disk_hits = 0;    // loaded from a cached binary
  std::size_t compiled = 0;     // compiled from source
  std::size_t not_written = 0;  // compiled, but the cache folder did not take the binary
};

class ProgramCache {
 public:
  // `cache_dir` "" means the default folder above; "off" disables the disk cache.
  ProgramCache(cl::Context context, cl::Device device, std::string cache_dir = "");

  // The program of kernels/<name> built with `options` (e.g. "-DRADIUS=6"). Throws BuildError
  // with the build log when it does not compile.
  cl::Program get(const std::string& name, const std::string& options = "");

  ProgramCacheStats stats() const;
  const std::string& cache_dir() const { return m_dir; }

  static std::string default_dir();

 private:
  cl::Program build_from_source(const std::string& name, const std::string& source,
                                const std::string& options);
  std::string m_dir;  // empty when the disk cache is off
  cl::Context m_context;
  cl::Device m_device;
  std::string m_device_key;
  mutable std::mutex m_mutex;
  std::map<std::string, cl::Program> m_programs;  // by name + options
  ProgramCacheStats m_stats;
};

}  // namespace furrow::opencl
