#include "furrow/opencl/program_cache.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "furrow/opencl/kernel_source.hpp"
#include "furrow/temporary_files.hpp"

namespace furrow::opencl {
namespace {

constexpr const char* k_magic = "furrow-program-binary 1\n";

// FNV-1a, 64 bit: a stable hash (std::hash is not stable across builds) for file names only;
// the full key is stored in the file and compared on load, so a collision is a miss.
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

bool read_binary(const std::filesystem::path& path, const std::string& key,
                 std::vector<unsigned char>& binary) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string magic(std::char_traits<char>::length(k_magic), '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic != k_magic) return false;
  std::uint64_t key_size = 0, binary_size = 0;
  in.read(reinterpret_cast<char*>(&key_size), sizeof key_size);
  if (!in || key_size != key.size()) return false;
  std::string stored(key_size, '\0');
  in.read(stored.data(), static_cast<std::streamsize>(key_size));
  if (!in || stored != key) return false;
  in.read(reinterpret_cast<char*>(&binary_size), sizeof binary_size);
  if (!in || binary_size == 0 || binary_size > (std::uint64_t(1) << 32)) return false;
  binary.resize(binary_size);
  in.read(reinterpret_cast<char*>(binary.data()), static_cast<std::streamsize>(binary_size));
  return static_cast<bool>(in);
}

// Written to a temporary name and renamed, so a concurrent reader never sees half a binary.
// A cache that cannot be written is not an error here (the next process compiles again); it
// returns false, which ProgramCacheStats::not_written counts (`furrow kernels` fails on it).
bool write_binary(const std::filesystem::path& path, const std::string& key,
                  const std::vector<unsigned char>& binary) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (!std::filesystem::is_directory(path.parent_path(), ec)) return false;
  remove_stale_temporaries(path.parent_path());
  const auto temp = temporary_path_for(path).string();
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    const std::uint64_t key_size = key.size(), binary_size = binary.size();
    out.write(k_magic, static_cast<std::streamsize>(std::char_traits<char>::length(k_magic)));
    out.write(reinterpret_cast<const char*>(&key_size), sizeof key_size);
    out.write(key.data(), static_cast<std::streamsize>(key.size()));
    out.write(reinterpret_cast<const char*>(&binary_size), sizeof binary_size);
    out.write(reinterpret_cast<const char*>(binary.data()),
              static_cast<std::streamsize>(binary.size()));
    if (!out) {
      out.close();
      std::filesystem::remove(temp, ec);
      return false;
    }
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return false;
  }
  return true;
}

std::string build_log(const cl::Program& program, const cl::Device& device) {
  try {
    return program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
  } catch (const cl::Error&) {
    return "(no build log)";
  }
}

}  // namespace

std::string ProgramCache::default_dir() {
  if (const char* env = std::getenv("FURROW_CACHE_DIR"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return std::string(xdg) + "/furrow/programs";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.cache/furrow/programs";
  return "";
}

ProgramCache::ProgramCache(cl::Context context, cl::Device device, std::string cache_dir)
    : m_dir(cache_dir.empty() ? default_dir() : std::move(cache_dir)),
      m_context(std::move(context)),
      m_device(std::move(device)) {
  if (m_dir == "off") m_dir.clear();
  try {
    const cl::Platform platform(m_device.getInfo<CL_DEVICE_PLATFORM>());
    m_device_key =
        m_device.getInfo<CL_DEVICE_NAME>() + "|" + platform.getInfo<CL_PLATFORM_VERSION>() + "|" +
        m_device.getInfo<CL_DRIVER_VERSION>() + "|" + m_device.getInfo<CL_DEVICE_VERSION>();
  } catch (const cl::Error& e) {
    rethrow(e, "opencl::ProgramCache::ProgramCache()");
  }
}

cl::Program ProgramCache::build_from_source(const std::string& name, const std::string& source,
                                            const std::string& options) {
  cl::Program program(m_context, source);
  fault_point(FaultSite::build, "opencl::ProgramCache::get()", "clBuildProgram");
  try {
    program.build(std::vector<cl::Device>{m_device}, options.c_str());
  } catch (const cl::Error& e) {
    if (e.err() == CL_BUILD_PROGRAM_FAILURE || e.err() == CL_INVALID_BUILD_OPTIONS)
      throw BuildError(name, options, build_log(program, m_device));
    rethrow(e, "opencl::ProgramCache::get()");
  }
  return program;
}

cl::Program ProgramCache::get(const std::string& name, const std::string& options) {
  const std::string source = kernel_source(name);
  const std::string memory_key = name + "\n" + options + "\n" + hex(fnv1a(source));
  std::lock_guard<std::mutex> lock(m_mutex);
  if (auto it = m_programs.find(memory_key); it != m_programs.end()) {
    ++m_stats.memory_hits;
    return it->second;
  }
  const std::string disk_key = m_device_key + "\n" + FURROW_VERSION + "\n" + memory_key;
  const std::filesystem::path file =
      m_dir.empty() ? std::filesystem::path()
                    : std::filesystem::path(m_dir) / (hex(fnv1a(disk_key)) + ".bin");
  try {
    std::vector<unsigned char> binary;
    if (!m_dir.empty() && read_binary(file, disk_key, binary)) {
      try {
        cl::Program program(m_context, std::vector<cl::Device>{m_device},
                            cl::Program::Binaries{binary});
        fault_point(FaultSite::build, "opencl::ProgramCache::get()", "clBuildProgram");
        program.build(std::vector<cl::Device>{m_device}, options.c_str());
        ++m_stats.disk_hits;
        m_programs.emplace(memory_key, program);
        return program;
      } catch (const cl::Error&) {
        // A binary the driver no longer accepts: fall through, compile, overwrite.
      } catch (const ClError&) {
        // The same, injected (opencl/fault_injection.hpp).
      }
    }
    cl::Program program = build_from_source(name, source, options);
    ++m_stats.compiled;
    if (!m_dir.empty()) {
      auto binaries = program.getInfo<CL_PROGRAM_BINARIES>();
      if (!binaries.empty() && !binaries.front().empty() &&
          !write_binary(file, disk_key, binaries.front()))
        ++m_stats.not_written;
    }
    m_programs.emplace(memory_key, program);
    return program;
  } catch (const cl::Error& e) {
    rethrow(e, "opencl::ProgramCache::get()");
  }
}

ProgramCacheStats ProgramCache::stats() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_stats;
}

}  // namespace furrow::opencl
