#include "results.hpp"

#include <cstdio>
#include <iostream>

namespace furrow::tools {

Results& results() {
  static Results r;
  return r;
}

void Results::path(const std::string& file) {
  if (m_json) {
    m_doc["outputs"].push_back(file);
    return;
  }
  std::fflush(stderr);
  std::cout << file << std::endl;
}

void Results::text(const std::string& text) {
  if (!m_json) std::cout << text << std::flush;
}

void Results::set(const std::string& key, nlohmann::json value) {
  if (m_json) m_doc[key] = std::move(value);
}

void Results::finish(const std::string& command) {
  if (!m_json) return;
  nlohmann::json doc = {{"schema_version", schema_version}, {"command", command}};
  if (!m_doc.contains("outputs")) doc["outputs"] = nlohmann::json::array();
  doc.update(m_doc);
  std::cout << doc.dump(2) << std::endl;
}

}  // namespace furrow::tools
