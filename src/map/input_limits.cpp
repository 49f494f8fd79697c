#include "furrow/map/input_limits.hpp"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <sstream>

#include "furrow/error.hpp"

namespace furrow::map {
namespace {

std::mutex g_mutex;
InputLimits g_limits;

struct Field {
  const char* name;
  std::uint64_t InputLimits::*member;
};
constexpr Field k_fields[] = {
    {"texels", &InputLimits::texels},
    {"image_side", &InputLimits::image_side},
    {"mesh_elements", &InputLimits::mesh_elements},
    {"attribute_bytes", &InputLimits::attribute_bytes},
    {"frames", &InputLimits::frames},
};

std::string field_names() {
  std::string names;
  for (const Field& f : k_fields) names += std::string(names.empty() ? "" : ", ") + f.name;
  return names;
}

}  // namespace

InputLimits input_limits() {
  // Set once by a command before it reads anything; read from many threads afterwards.
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_limits;
}

void set_input_limits(const InputLimits& limits) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_limits = limits;
}

InputLimits parse_input_limits(const std::string& text, InputLimits base) {
  std::stringstream entries(text);
  for (std::string entry; std::getline(entries, entry, ',');) {
    const auto eq = entry.find('=');
    const std::string name = entry.substr(0, eq);
    const Field* field = nullptr;
    for (const Field& f : k_fields)
      if (name == f.name) field = &f;
    if (eq == std::string::npos || field == nullptr)
      throw UsageError("--limits '" + entry + "': expected NAME=VALUE with NAME one of " +
                       field_names());
    const std::string value = entry.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    // Whole numbers from 1 to 2^62 (1e8 style allowed): a limit of 0 would refuse every file.
    if (value.empty() || end != value.c_str() + value.size() || !(v >= 1) || v > 4.6e18 ||
        v != std::floor(v))
      throw UsageError("--limits " + name + "=" + value +
                       ": expected a whole number from 1 to 4.6e18");
    base.*(field->member) = std::uint64_t(v);
  }
  return base;
}

std::string to_string(const InputLimits& limits) {
  std::string s;
  for (const Field& f : k_fields)
    s += std::string(s.empty() ? "" : ",") + f.name + "=" + std::to_string(limits.*(f.member));
  return s;
}

void check_limit(const char* fn, const std::string& path, const std::string& field,
                 std::uint64_t value, std::uint64_t limit, const char* limit_name) {
  if (value <= limit) return;
  throw InputError(std::string(fn) + ": '" + path + "': " + field + " is " + std::to_string(value) +
                   ", above the limit of " + std::to_string(limit) + " (raise it with --limits " +
                   limit_name + "=N if the file is right)");
}

}  // namespace furrow::map
