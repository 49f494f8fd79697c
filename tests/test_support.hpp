// Helpers shared by the tests: where ../shared/data is, and scratch folders.
#pragma once

#include <filesystem>
#include <string>

namespace furrow::test {

// ../shared/data beside the project root (or $FURROW_SHARED_DATA); empty when absent, so that
// tests using it skip with a message instead of failing in a clone elsewhere.
std::filesystem::path shared_data_dir();

// A fresh, empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return m_path; }
  std::string file(const std::string& name) const { return (m_path / name).string(); }

 private:
  std::filesystem::path m_path;
};

}  // namespace furrow::test
