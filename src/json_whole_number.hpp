// A JSON number read as a whole number of an integer type, private to the layers that read JSON
// files (ops, mesh, pipeline): nlohmann's get<int>() of 1e26 is undefined behaviour (a float
// cast out of range, found by tests/fuzz fuzz_tuning_profile), and of 2.5 it truncates.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace furrow::detail {

// `v` as T when it is a whole number that T holds; else nlohmann's type_error (302), which
// every reader turns into an InputError naming its file.
template <class T>
T whole_number(const nlohmann::json& v) {
  const auto fail = [&]() -> T {
    throw nlohmann::json::type_error::create(
        302,
        "expected a whole number from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
            std::to_string(std::numeric_limits<T>::max()) + ", not " + v.dump(),
        &v);
  };
  constexpr double lo = double(std::numeric_limits<T>::min());
  constexpr double hi = double(std::numeric_limits<T>::max());
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    return double(u) <= hi && u <= std::uint64_t(std::numeric_limits<T>::max()) ? T(u) : fail();
  }
  if (v.is_number_integer()) {
    const std::int64_t i = v.get<std::int64_t>();
    if (std::numeric_limits<T>::is_signed)
      return i >= std::int64_t(std::numeric_limits<T>::min()) &&
                     i <= std::int64_t(std::numeric_limits<T>::max())
                 ? T(i)
                 : fail();
    return i >= 0 && std::uint64_t(i) <= std::uint64_t(std::numeric_limits<T>::max()) ? T(i)
                                                                                      : fail();
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    // hi rounds up for 64-bit types: strictly below it, so that T(d) is defined.
    return d >= lo && d < hi && d == std::floor(d) ? T(d) : fail();
  }
  return fail();
}

// An array of whole numbers, each as whole_number<T>.
template <class T>
std::vector<T> whole_numbers(const nlohmann::json& v) {
  if (!v.is_array())
    throw nlohmann::json::type_error::create(
        302, "expected an array of whole numbers, not " + std::string(v.type_name()), &v);
  std::vector<T> out;
  out.reserve(v.size());
  for (const auto& x : v) out.push_back(whole_number<T>(x));
  return out;
}

// The member `key` of `o` as whole_number<T>, `fallback` when absent.
template <class T>
T whole_number_or(const nlohmann::json& o, const char* key, T fallback) {
  const auto it = o.find(key);
  return it == o.end() ? fallback : whole_number<T>(*it);
}

}  // namespace furrow::detail
