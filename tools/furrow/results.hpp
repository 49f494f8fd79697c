// What a command prints on stdout is its result and nothing else (docs/cli.md "stdout and
// stderr"): the paths it wrote, one a line, or with --json one JSON object with a
// schema_version. Logs and progress go to stderr (progress.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace furrow::tools {

class Results {
 public:
  static constexpr int schema_version = 1;

  // With --json: stdout becomes one JSON document, printed by finish().
  void use_json(bool on) { m_json = on; }
  bool json() const { return m_json; }

  // A file or folder the command wrote: a line on stdout now, or an entry of "outputs".
  void path(const std::string& file);
  // The command's result as text (info's report, devices' list); in JSON mode it is dropped in
  // favour of the fields the command sets.
  void text(const std::string& text);
  // A field of the JSON document ("summary", "devices", ...); ignored in text mode.
  void set(const std::string& key, nlohmann::json value);

  // Prints the JSON document, if asked for; main() calls it once the command succeeded.
  void finish(const std::string& command);

 private:
  bool m_json = false;
  nlohmann::json m_doc = nlohmann::json::object();
};

// The one Results of this process.
Results& results();

}  // namespace furrow::tools
