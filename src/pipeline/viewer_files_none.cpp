// The viewer's files where furrow was built without web/'s npm packages: none (write_viewer then
// says how to get them).
#include "furrow/pipeline/viewer.hpp"

namespace furrow::pipeline {

const std::vector<std::pair<std::string, std::string>>& viewer_files() {
  static const std::vector<std::pair<std::string, std::string>> none;
  return none;
}

}  // namespace furrow::pipeline
