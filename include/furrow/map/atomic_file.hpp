// Writes that never leave half a file under the final name: the caller writes to temp_path(),
// then commit() renames it into place; a destructor without commit() removes the temporary.
#pragma once

#include <string>

namespace furrow::map {

class AtomicFile {
 public:
  // Throws OutputError when the destination folder does not exist or is not writable.
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // In the destination's folder (so the rename stays on one file system), unique per process.
  const std::string& temp_path() const { return m_temp_path; }
  const std::string& final_path() const { return m_final_path; }
  // Renames the temporary into place; throws OutputError naming both paths on failure.
  void commit();

 private:
  std::string m_final_path;
  std::string m_temp_path;
  bool m_committed = false;
};

}  // namespace furrow::map
