// The keys a JSON object may have, private to the readers of furrow's own JSON files (job files,
// sequences, batch manifests): each refuses a key it does not know, so that a typo ("wieghts",
// "scael") does not fall back to a default with exit 0. Each reader words its own message (it
// names its file and where the object is); this finds the key and lists what was expected.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

namespace furrow::detail {

struct UnknownKey {
  std::string key;    // the first key of the object not among those known
  std::string known;  // the known keys, "a, b, c", for the message
};

// The first key of the object `o` that is not in `known`; none when all are known.
inline std::optional<UnknownKey> unknown_key(const nlohmann::json& o,
                                             const std::set<std::string>& known) {
  for (const auto& item : o.items())
    if (!known.count(item.key())) {
      UnknownKey u{item.key(), ""};
      for (const auto& k : known) u.known += (u.known.empty() ? "" : ", ") + k;
      return u;
    }
  return std::nullopt;
}

}  // namespace furrow::detail
