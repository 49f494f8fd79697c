#include "test_support.hpp"

#include <unistd.h>
#include <atomic>
#include <cstdlib>
#include <random>

namespace furrow::test {

std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("FURROW_SHARED_DATA")) {
    if (std::filesystem::is_directory(env)) return env;
  }
  const std::filesystem::path p =
      std::filesystem::path(FURROW_SOURCE_DIR) / ".." / "shared" / "data";
  if (std::filesystem::is_directory(p)) return std::filesystem::canonical(p);
  return {};
}

ScratchDir::ScratchDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  m_path = std::filesystem::temp_directory_path() /
           ("furrow-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + "-" +
            std::to_string(rd()));
  std::filesystem::create_directories(m_path);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(m_path, ec);
}

}  // namespace furrow::test
