// Parsing the NAME=VALUE and comma-list arguments of the commands, with one clear message.
#pragma once

#include <cctype>
#include <sstream>
#include <string>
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
      out.push_back(T(std::stod(item, &used)));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError(what + " \"" + text + "\" is not a comma-separated list of numbers");
    }
  }
  return out;
}

}  // namespace furrow::tools
