#include "furrow/pipeline/names.hpp"

#include <filesystem>

#include "furrow/error.hpp"

namespace furrow::pipeline {

std::string unsafe_name_reason(const std::string& name) {
  if (name.empty()) return "a name may not be empty";
  if (name.size() > k_max_name_length)
    return "a name may be " + std::to_string(k_max_name_length) + " characters at most";
  for (unsigned char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return "a name may hold only letters, digits, _ and -";
  }
  return "";
}

bool is_safe_name(const std::string& name) {
  return unsafe_name_reason(name).empty();
}

std::string path_inside(const std::string& folder, const std::string& file_name) {
  namespace fs = std::filesystem;
  const fs::path name(file_name);
  const bool plain = !file_name.empty() && name.filename() == name && file_name != "." &&
                     file_name != ".." && file_name.find('/') == std::string::npos &&
                     file_name.find('\\') == std::string::npos;
  const fs::path base = fs::path(folder).lexically_normal();
  const fs::path joined = (base / name).lexically_normal();
  const auto rel = joined.lexically_relative(base);
  if (!plain || rel.empty() || *rel.begin() == "..")
    throw InternalError("pipeline::path_inside(): '" + file_name + "' would leave the folder '" +
                        folder + "'");
  return joined.string();
}

}  // namespace furrow::pipeline
