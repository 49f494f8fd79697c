// The `furrow` subcommands: each is a function from its arguments to an exit code, registered in
// command.cpp. Errors are thrown (furrow/error.hpp) and turned into one line and an exit code by
// main.cpp.
#pragma once

#include <boost/program_options.hpp>
#include <string>
#include <vector>

namespace furrow::tools {

using Args = std::vector<std::string>;  // the arguments after the subcommand's name

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
};

const std::vector<Command>& commands();

// Parses `args` against `options` (a --help flag is added) and the positionals; prints the usage
// line, the options and the example and returns false on --help.
bool parse_args(const Args& args, boost::program_options::options_description& options,
                const boost::program_options::positional_options_description& positionals,
                boost::program_options::variables_map& vm, const std::string& usage,
                const std::string& example);

int cmd_devices(const Args& args);
int cmd_info(const Args& args);
int cmd_kernels(const Args& args);
int cmd_extract(const Args& args);
int cmd_normals(const Args& args);
int cmd_correspond(const Args& args);
int cmd_landmarks(const Args& args);
int cmd_correspond_error(const Args& args);
int cmd_bake(const Args& args);
int cmd_transfer(const Args& args);
int cmd_animate(const Args& args);
int cmd_run(const Args& args);
int cmd_preview(const Args& args);
int cmd_smooth(const Args& args);
int cmd_synth(const Args& args);
int cmd_demo(const Args& args);
int cmd_evaluate_jerry(const Args& args);
int cmd_resample(const Args& args);
int cmd_tune(const Args& args);

}  // namespace furrow::tools
