// The first check of every input file, for every reader (maps here; meshes, landmarks,
// templates and correspondences in the mesh layer above), so that a missing file or a folder
// gets one clear message before a codec gives a vaguer one. The file is noted as an input of
// the run, which its outputs may not replace (furrow/input_files.hpp).
#pragma once

#include <filesystem>
#include <string>

#include "furrow/error.hpp"
#include "furrow/input_files.hpp"

namespace furrow::map {

// Why `path` cannot be read as an input file ("it does not exist", "it is not a regular file"),
// or "" where it is a regular file (which is then noted as an input: input_files.hpp). For
// readers whose messages say it their own way.
inline std::string open_input_file_why(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return "it does not exist";
  if (!std::filesystem::is_regular_file(path, ec)) return "it is not a regular file";
  note_input_file(path);
  return "";
}

// Throws InputError naming `fn` and `path` unless path is an existing regular file.
inline void require_input_file(const char* fn, const std::string& path) {
  const std::string why = open_input_file_why(path);
  if (!why.empty()) throw InputError(std::string(fn) + ": '" + path + "': " + why);
}

}  // namespace furrow::map
