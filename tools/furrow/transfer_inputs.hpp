// What `furrow transfer` and `furrow animate` share: the detail maps, the example meshes, the
// target and their places in the atlas, the transfer options and the per-frame outputs,
// parsed from options into a pipeline::Job.
#pragma once

#include <boost/program_options.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "atlas_source.hpp"
#include "furrow/pipeline/job.hpp"

namespace furrow::tools {

struct TransferInputs {
  // Filled by add_options() + finish_parsing().
  std::vector<std::pair<std::string, std::string>> details;  // name, detail maps
  std::map<std::string, std::string> expressions;            // name -> mesh
  // Coarse example meshes beside the detailed ones (docs/method.md 4.1): both or neither.
  std::string coarse_neutral;
  std::map<std::string, std::string> coarse_expressions;  // name -> mesh
  std::string neutral, target, template_path, gains,
      blend = "log", green = "y+", tangents = "frame", udim_tiles = "all", compression = "zip";
  AtlasSource neutral_atlas, target_atlas;
  pipeline::TransferOptions options;
  pipeline::FrameOutputOptions output;
  int zip_level = -1;  // --zip-level; -1: not given (OpenEXR's default)
  double feather_mm = 5.0, unit_mm = 10.0;
  double sparse_bound = 1e-3;  // degrees (pipeline::Job::transfer_sparse_bound)
  bool no_tangent_space = false;
  bool through_atlas = false;  // large scale through the atlas even where topology is shared

  void add_options(boost::program_options::options_description& options);
  // Parses the NAME=FILE lists and checks names and numbers. Throws UsageError.
  void finish_parsing();
  std::vector<std::string> names() const;
  // The job these options describe (pipeline/job.hpp), writing into `out_dir`; nothing but
  // the frames is written there (no placed landmarks or correspondences).
  pipeline::Job job(const std::string& out_dir) const;

 private:
  std::vector<std::string> m_detail_args, m_expression_args, m_coarse_args;
};

// "--region-weight REGION:NAME=W" values into `out` (names checked against `names`).
void parse_region_weights(const std::vector<std::string>& args,
                          const std::vector<std::string>& names,
                          std::map<std::string, std::map<std::string, float>>& out);

// Throws UsageError naming the region when the template has no such region.
void check_regions(const std::map<std::string, std::map<std::string, float>>& region_weights,
                   const mesh::FaceTemplate& t);

}  // namespace furrow::tools
