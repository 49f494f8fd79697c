// Parsing the NAME=VALUE and comma-list arguments of the commands, with one clear message.
#pragma once

#include <cctype>
#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/pipeline/names.hpp"

namespace furrow::tools {

// NAME=VALUE; NAME of letters, digits, _ and - (pipeline/names.hpp). `what` names the option in
// messages, e.g. "furrow extract: --expression".
inline std::pair<std::string, std::string> parse_named(const std::string& text,
                                                       const std::string& what) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError(what + " \"" + text + "\" is not NAME=VALUE");
  const std::string name = text.substr(0, eq);
  const std::string why = pipeline::unsafe_name_reason(name);
  if (!why.empty()) throw UsageError(what + ": name \"" + name + "\": " + why);
  return {name, text.substr(eq + 1)};
}

// "1,2.5,3" -> numbers (parsed as double, then given as T).
template <class T = float>
std::vector<T> parse_numbers(const std::string& text, const std::string& what) {
  std::vector<T> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      // Finite, and finite as T (1e30 is no float).
      if (used != item.size() || !std::isfinite(v) ||
          (std::is_floating_point_v<T> && !std::isfinite(double(T(v)))))
        throw std::invalid_argument(item);
      out.push_back(T(v));
    } catch (const std::exception&) {
      throw UsageError(what + " \"" + text + "\" is not a comma-separated list of finite numbers");
    }
  }
  return out;
}

}  // namespace furrow::tools
