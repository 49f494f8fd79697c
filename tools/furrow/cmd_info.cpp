#include <iostream>

#include "command.hpp"
#include "furrow/map/map_info.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_info(const Args& args) {
  po::options_description options("furrow info");
  std::vector<std::string> files;
  options.add_options()("file", po::value(&files)->required(), "map files (EXR, PNG, JPEG)");
  po::positional_options_description positionals;
  positionals.add("file", -1);
  po::variables_map vm;
  if (!parse_args(args, options, positionals, vm, "furrow info FILE...",
                  "furrow info detail_smile.exr"))
    return 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i) std::cout << '\n';
    std::cout << map::format_map_info(map::inspect_map(files[i]));
  }
  return 0;
}

}  // namespace furrow::tools
