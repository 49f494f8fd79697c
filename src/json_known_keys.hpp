// The keys of furrow's JSON files, private to their readers (job files, sequences, batch
// manifests, landmarks, templates): each refuses a key it does not know, so that a typo
// ("wieghts", "scael") does not fall back to a default with exit 0, and every reader refuses a
// key given twice in one object (nlohmann keeps the last silently: "unit_mm": 190 and then
// "unit_mm": 10 would run at 10). Each reader words its own message (it names its file and where
// the object is); these find the key.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

// `input` (a string or a stream) parsed as Json::parse does (nlohmann::json, or ordered_json
// where the order of keys is kept), with a key given twice in one object refused by a
// nlohmann::json::exception (other_error 501) naming it, which the readers report as they
// report a syntax error.
template <class Json = nlohmann::json, class Input>
Json parse_json_keys_once(Input&& input) {
  std::vector<std::set<std::string>> open;  // the keys of each object being read, innermost last
  const typename Json::parser_callback_t each = [&](int, typename Json::parse_event_t event,
                                                    Json& parsed) {
    using Event = typename Json::parse_event_t;
    if (event == Event::object_start) {
      open.emplace_back();
    } else if (event == Event::object_end) {
      if (!open.empty()) open.pop_back();
    } else if (event == Event::key && !open.empty()) {
      const std::string& key = parsed.template get_ref<const std::string&>();
      if (!open.back().insert(key).second)
        throw nlohmann::json::other_error::create(
            501, "the key \"" + key + "\" is given twice in one object; expected each once",
            static_cast<const nlohmann::json*>(nullptr));
    }
    return true;
  };
  return Json::parse(std::forward<Input>(input), each);
}

}  // namespace furrow::detail
