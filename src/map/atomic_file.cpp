#include "furrow/map/atomic_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "furrow/error.hpp"
#include "furrow/input_files.hpp"
#include "furrow/temporary_files.hpp"

namespace furrow::map {

namespace fs = std::filesystem;

namespace {

bool same_bytes(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::file_size(a, ec) != fs::file_size(b, ec) || ec) return false;
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  return std::equal(std::istreambuf_iterator<char>(fa), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(fb));
}

}  // namespace

AtomicFile::AtomicFile(std::string final_path) : m_final_path(std::move(final_path)) {
  if (m_final_path.empty()) {
    throw OutputError("map::AtomicFile::AtomicFile(): empty output path");
  }
  const fs::path target(m_final_path);
  const fs::path name = target.filename();
  if (name.empty() || name == "." || name == "..") {
    throw OutputError("map::AtomicFile::AtomicFile(): output path '" + m_final_path +
                      "' names a folder, expected a file");
  }
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw OutputError("map::AtomicFile::AtomicFile(): the folder '" + folder.string() + "' of '" +
                      m_final_path + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw OutputError("map::AtomicFile::AtomicFile(): the folder '" + folder.string() + "' of '" +
                      m_final_path + "' is not writable");
  }
  if (fs::is_directory(target, ec)) {
    throw OutputError("map::AtomicFile::AtomicFile(): output path '" + m_final_path +
                      "' is an existing folder, expected a file");
  }
  // What a killed run left in this folder goes first (furrow/temporary_files.hpp).
  remove_stale_temporaries(folder);
  m_temp_path = temporary_path_for(target).string();
}

AtomicFile::~AtomicFile() {
  if (!m_committed) {
    std::error_code ec;
    fs::remove(m_temp_path, ec);
  }
}

void AtomicFile::commit() {
  if (m_committed) {
    throw InternalError("map::AtomicFile::commit(): '" + m_final_path + "' was already committed");
  }
  std::error_code ec;
  if (!fs::is_regular_file(m_temp_path, ec)) {
    throw OutputError("map::AtomicFile::commit(): the temporary file '" + m_temp_path + "' for '" +
                      m_final_path + "' was not written");
  }
  // Inputs are never modified (furrow/input_files.hpp): an output over an input of this run is
  // refused, unless it has the input's bytes already (then nothing changes).
  if (is_guarded_input_file(m_final_path)) {
    const bool unchanged = same_bytes(m_temp_path, m_final_path);
    fs::remove(m_temp_path, ec);
    if (unchanged) {
      m_committed = true;
      return;
    }
    throw OutputError("'" + m_final_path +
                      "' is an input of this command, and an output would replace it with other "
                      "content; inputs are never modified: expected an output path (-o) that is "
                      "not an input");
  }
  fs::rename(m_temp_path, m_final_path, ec);
  if (ec) {
    throw OutputError("map::AtomicFile::commit(): cannot rename '" + m_temp_path + "' to '" +
                      m_final_path + "': " + ec.message());
  }
  m_committed = true;
}

}  // namespace furrow::map
