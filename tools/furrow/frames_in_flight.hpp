// --frames-in-flight N (run, animate; docs/cli.md): frames computed ahead of the one being
// written (pipeline::RenderOptions::frames_in_flight), checked before any slow work.
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "furrow/error.hpp"

namespace furrow::tools {

struct FramesInFlight {
  int value = 2;
  void add_to(boost::program_options::options_description& options) {
    options.add_options()("frames-in-flight",
                          boost::program_options::value(&value)->default_value(value),
                          "frames computed ahead of the one being written (each holds its maps "
                          "until written; the files are the same for any number)");
  }
  int checked() const {
    if (value < 1)
      throw UsageError("--frames-in-flight " + std::to_string(value) + ", expected 1 or more");
    return value;
  }
};

}  // namespace furrow::tools
