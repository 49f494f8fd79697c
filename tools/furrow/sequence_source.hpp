// The options that say where `furrow animate` gets its sequence (pipeline/sequence_input.hpp):
// keyframes, weight curves (with a name map), or a coarse capture of the target.
#pragma once

#include <boost/program_options.hpp>

#include "furrow/pipeline/sequence_input.hpp"

namespace furrow::tools {

struct SequenceSource {
  pipeline::SequenceInput input;

  void add_options(boost::program_options::options_description& options);
  // The input given; UsageError for a bad combination of options or a bad frame range.
  pipeline::SequenceInput checked() const;
};

}  // namespace furrow::tools
