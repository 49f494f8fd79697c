#include "furrow/map/output_folder.hpp"

#include <filesystem>

#include "furrow/error.hpp"

namespace furrow::map {

void make_output_folder(const std::string& dir, const std::string& who) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::error_code is_ec;
  if (fs::is_directory(dir, is_ec)) return;
  std::error_code exists_ec;
  const bool exists = fs::exists(dir, exists_ec);
  const std::string why = exists  ? "it is a file, not a folder"
                          : ec    ? ec.message()
                          : is_ec ? is_ec.message()
                                  : "it is not there after it was made";
  throw OutputError(who + ": cannot create the folder '" + dir + "': " + why);
}

}  // namespace furrow::map
