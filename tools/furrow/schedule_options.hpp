// The options every map-processing command shares: device, numerics and schedule.
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "furrow/ops/op_options.hpp"

namespace furrow::tools {

struct DeviceOptions {
  std::string device;
  std::string storage = "float";
  std::string blur = "direct";
  ops::Schedule schedule;

  void add_to(boost::program_options::options_description& options);
  ops::Numerics numerics() const;
};

}  // namespace furrow::tools
