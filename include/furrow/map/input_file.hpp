// The first check of every input file, for every reader (maps here; meshes, landmarks,
// templates and correspondences in the mesh layer above), so that a missing file or a folder
// gets one clear message before a codec gives a vaguer one.
#pragma once

#include <filesystem>
#include <string>

#include "furrow/error.hpp"

namespace furrow::map {

// Throws InputError naming `fn` and `path` unless path is an existing regular file.
inline void require_input_file(const char* fn, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(std::string(fn) + ": '" + path + "' does not exist");
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(std::string(fn) + ": '" + path + "' is not a regular file");
}

}  // namespace furrow::map
