#include <nlohmann/json.hpp>

#include "command.hpp"
#include "furrow/map/map_info.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

namespace {

nlohmann::json to_json(const map::Box2i& b) {
  return {{"min_x", b.min_x}, {"min_y", b.min_y}, {"max_x", b.max_x}, {"max_y", b.max_y}};
}

nlohmann::json to_json(const map::MapInfo& info) {
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : info.parts) {
    nlohmann::json channels = nlohmann::json::array();
    for (const auto& c : p.channels)
      channels.push_back({{"name", c.name},
                          {"type", c.type},
                          {"x_sampling", c.x_sampling},
                          {"y_sampling", c.y_sampling},
                          {"min", c.min},
                          {"max", c.max},
                          {"nan_count", c.nan_count},
                          {"inf_count", c.inf_count}});
    nlohmann::json part = {{"name", p.name},
                           {"type", p.type},
                           {"data_window", to_json(p.data_window)},
                           {"display_window", to_json(p.display_window)},
                           {"width", p.data_window.width()},
                           {"height", p.data_window.height()},
                           {"compression", p.compression},
                           {"tiled", p.tiled},
                           {"line_order", p.line_order},
                           {"channels", channels},
                           {"attributes", p.attributes},
                           {"supported", p.supported}};
    if (p.tiled)
      part["tiles"] = {
          {"width", p.tile_width}, {"height", p.tile_height}, {"levels", p.tile_levels}};
    if (!p.supported) part["unsupported_why"] = p.unsupported_why;
    parts.push_back(part);
  }
  return {{"path", info.path},
          {"format", info.format},
          {"bit_depth", info.bit_depth},
          {"parts", parts}};
}

}  // namespace

int cmd_info(const Args& args) {
  po::options_description options("furrow info");
  std::vector<std::string> files;
  bool json = false;
  options.add_options()                                                      //
      ("file", po::value(&files)->required(), "map files (EXR, PNG, JPEG)")  //
      ("json", po::bool_switch(&json), "print one JSON document (docs/cli.md) on stdout");
  po::positional_options_description positionals;
  positionals.add("file", -1);
  po::variables_map vm;
  if (!parse_args(args, options, positionals, vm, "furrow info FILE... [--json]",
                  "furrow info detail_smile.exr --json"))
    return 0;
  results().use_json(json);
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t i = 0; i < files.size(); ++i) {
    const map::MapInfo info = map::inspect_map(files[i]);
    all.push_back(to_json(info));
    results().text((i ? "\n" : "") + map::format_map_info(info));
  }
  results().set("files", all);
  return 0;
}

}  // namespace furrow::tools
