// Shared by the fuzz targets (tests/fuzz, README "Fuzzing"): libFuzzer's bytes become a file,
// because furrow's readers, like its users, take paths; the reader must answer bad bytes with an
// InputError. Anything else escapes to libFuzzer and is a finding: a crash, a sanitizer report,
// an internal error or bad_alloc (bad input is never exit 1), an allocation above -malloc_limit_mb
// or a slow input.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "furrow/error.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::fuzz {

// The fuzzer's own folder: tmpfs where there is one, so that a file a run costs no disk I/O;
// removed at exit.
class FuzzFolder {
 public:
  FuzzFolder() {
    const char* base = std::getenv("FURROW_FUZZ_TMP");
    const std::string root = base != nullptr                 ? base
                             : access("/dev/shm", W_OK) == 0 ? "/dev/shm"
                                                             : "/tmp";
    m_path = root + "/furrow-fuzz-" + std::to_string(getpid());
    mkdir(m_path.c_str(), 0700);
  }
  ~FuzzFolder() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  const std::string& path() const { return m_path; }

 private:
  std::string m_path;
};

inline const std::string& fuzz_folder() {
  static const FuzzFolder folder;
  return folder.path();
}

// The limits a user lowers with --limits, lowered here so that every input runs in
// about a millisecond: a 256^2 image, 2^16 mesh elements, 4096 frames, 64 kB attributes.
inline void lower_input_limits() {
  map::set_input_limits(map::parse_input_limits(
      "texels=65536,image_side=4096,mesh_elements=65536,frames=4096,attribute_bytes=65536",
      map::InputLimits{}));
}

// Writes the bytes to fuzz_folder()/input<extension> and calls read(path).
template <class Read>
int read_as_file(const std::uint8_t* data, std::size_t size, const char* extension, Read&& read) {
  const std::string path = fuzz_folder() + "/input" + extension;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    read(path);
  } catch (const InputError&) {
    // the answer to bad bytes
  }
  return 0;
}

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace furrow::fuzz

// Every target lowers the limits first.
#define FURROW_FUZZ_INIT                               \
  extern "C" int LLVMFuzzerInitialize(int*, char***) { \
    furrow::fuzz::lower_input_limits();                \
    return 0;                                          \
  }
