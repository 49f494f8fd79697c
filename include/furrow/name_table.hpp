// The names of an enum's values, for the enums that options, job files and outputs spell out
// (storage precision, blur algorithm, blend mode, ...): one table per enum gives both
// directions, so that every to_string prints and every parse_* accepts the same names, and
// every parse error lists the accepted values the same way:
//
//   ops::parse_blur_algorithm(): blur algorithm "fast": expected one of direct, box5, auto
//
//   constexpr auto k_blur_names = name_table<BlurAlgorithm>(
//       "blur algorithm", {{BlurAlgorithm::direct, "direct"}, {BlurAlgorithm::box5, "box5"},
//                          {BlurAlgorithm::automatic, "auto"}});
//   const char* to_string(BlurAlgorithm a) { return k_blur_names.name(a); }
//   BlurAlgorithm parse_blur_algorithm(const std::string& text) {
//     return k_blur_names.parse<UsageError>(text, "ops::parse_blur_algorithm()");
//   }
//
// A value's first entry is its name (what name() gives); later entries of the same value are
// aliases that parse() also accepts ("f32" for "float").
#pragma once

#include <array>
#include <cctype>
#include <cstddef>
#include <string>

#include "furrow/error.hpp"

namespace furrow {

enum class NameCase { exact, ignore };  // whether parse() compares names ignoring ASCII case

template <class Enum>
struct NameEntry {
  Enum value;
  const char* name;
};

template <class Enum, std::size_t N>
class NameTable {
 public:
  constexpr NameTable(const char* what, const std::array<NameEntry<Enum>, N>& entries,
                      NameCase name_case)
      : m_what(what), m_entries(entries), m_case(name_case) {}

  // The value's name. A value without one is a bug (InternalError naming the table).
  const char* name(Enum value) const {
    for (const auto& e : m_entries)
      if (e.value == value) return e.name;
    throw InternalError("to_string(): " + std::string(m_what) + " " +
                        std::to_string(static_cast<long long>(value)) + " has no name");
  }

  // The value named `text`; otherwise throws E (UsageError for an option, InputError for a
  // file's value) naming `where`, the text and every accepted name.
  template <class E>
  Enum parse(const std::string& text, const char* where) const {
    for (const auto& e : m_entries)
      if (same(text, e.name)) return e.value;
    throw E(std::string(where) + ": " + m_what + " \"" + text + "\": expected one of " + names());
  }

  // Every accepted name, aliases included, in table order: "direct, box5, auto".
  std::string names() const {
    std::string out;
    for (const auto& e : m_entries) out += (out.empty() ? "" : ", ") + std::string(e.name);
    return out;
  }

  const std::array<NameEntry<Enum>, N>& entries() const { return m_entries; }

 private:
  bool same(const std::string& text, const char* name) const {
    std::size_t i = 0;
    for (; name[i] != '\0'; ++i) {
      if (i == text.size()) return false;
      const auto a = static_cast<unsigned char>(text[i]), b = static_cast<unsigned char>(name[i]);
      if (m_case == NameCase::ignore ? std::tolower(a) != std::tolower(b) : a != b) return false;
    }
    return i == text.size();
  }

  const char* m_what;  // what the values are, for messages: "blur algorithm"
  std::array<NameEntry<Enum>, N> m_entries;
  NameCase m_case;
};

// A table from a braced list of {value, "name"} entries (N is counted from the list).
template <class Enum, std::size_t N>
constexpr NameTable<Enum, N> name_table(const char* what, const NameEntry<Enum> (&entries)[N],
                                        NameCase name_case = NameCase::exact) {
  std::array<NameEntry<Enum>, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = entries[i];
  return NameTable<Enum, N>(what, a, name_case);
}

}  // namespace furrow
