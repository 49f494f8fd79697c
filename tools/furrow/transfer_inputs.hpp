// What `furrow transfer`, `furrow animate` and `furrow run` share: the detail maps, the example
// meshes, the target and their places in the atlas, the transfer options and the per-frame
// outputs; parsed from options (or filled in by a job file) and loaded into a TransferSetup.
#pragma once

#include <boost/program_options.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "atlas_source.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::tools {

struct TransferInputs {
  // Filled by add_options() + finish_parsing(), or directly (furrow run).
  std::vector<std::pair<std::string, std::string>> details;  // name, detail maps
  std::map<std::string, std::string> expressions;            // name -> mesh
  std::string neutral, target, template_path, gains, blend = "log", green = "y+";
  AtlasSource neutral_atlas, target_atlas;
  pipeline::TransferOptions options;
  pipeline::FrameOutputOptions output;
  double feather_mm = 5.0, unit_mm = 10.0;
  bool no_tangent_space = false;
  bool through_atlas = false;  // large scale through the atlas even where topology is shared

  void add_options(boost::program_options::options_description& options);
  // Parses the NAME=FILE lists and checks names and numbers; `command` names the command in
  // messages. Throws UsageError.
  void finish_parsing(const std::string& command);
  std::vector<std::string> names() const;

  struct Loaded {
    std::unique_ptr<mesh::FaceTemplate> face_template;
    pipeline::TransferSetup setup;
    std::string form;  // the detail files' cancel form
  };
  // Reads every file and transfers the expressions' shapes onto the target.
  Loaded load(const std::string& command) const;

 private:
  std::vector<std::string> m_detail_args, m_expression_args;
};

// "--region-weight REGION:NAME=W" values into `out` (names checked against `names`).
void parse_region_weights(const std::vector<std::string>& args,
                          const std::vector<std::string>& names, const std::string& command,
                          std::map<std::string, std::map<std::string, float>>& out);

// Throws UsageError naming the region when the template has no such region.
void check_regions(const std::map<std::string, std::map<std::string, float>>& region_weights,
                   const mesh::FaceTemplate& t, const std::string& command);

}  // namespace furrow::tools
