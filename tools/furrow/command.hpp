// The `furrow` subcommands: each is a function from its arguments to an exit code, registered in
// command.cpp. Errors are thrown (furrow/error.hpp) and turned into one line and an exit code by
// main.cpp. The contract every command keeps (option spellings, stdout and stderr, exit codes)
// is docs/cli.md; tests/cli_contract.sh checks it over every command's --help.
#pragma once

#include <boost/program_options.hpp>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "furrow/error.hpp"

namespace furrow::tools {

using Args = std::vector<std::string>;  // the arguments after the subcommand's name

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
};

const std::vector<Command>& commands();

// The one default map size (docs/cli.md "Map size"): every command that makes maps from meshes
// (bake, resample, synth, demo, a job's maps.size) makes them 1024 texels a side unless told
// otherwise; 4096 is the production size. Commands that read maps keep their size.
constexpr int default_map_size = 1024;

// An option spelling that the CLI contract (docs/cli.md) replaced: given, it is refused with a
// message that names the new spelling.
struct RenamedOption {
  const char* command;  // "" for every command
  const char* old_spelling;
  const char* new_spelling;
};
const std::vector<RenamedOption>& renamed_options();

// Parses `args` against `options` (a --help flag is added) and the positionals, which are
// options of `options` too but shown and reported as arguments (`MESH`, not `--mesh arg`).
// Abbreviated option names are not guessed. Prints the usage line, the arguments, the options
// and the example, and returns false, on --help. A missing argument, an unknown or renamed
// option is a UsageError naming it.
bool parse_args(const Args& args, boost::program_options::options_description& options,
                const boost::program_options::positional_options_description& positionals,
                boost::program_options::variables_map& vm, const std::string& usage,
                const std::string& example);

// The value of a --frames option: given, it is a frame range (docs/sequences.md), checked as the
// options are parsed, before any slow work; an empty one is refused too (it would make every
// frame, where the job file refuses "frames": "").
boost::program_options::typed_value<std::string>* frame_range_value(std::string* target);

// What `parse` returns, an InputError it throws (a bad value of `option`) made a UsageError
// naming the option: a bad option is a usage error (exit 2), whichever parser refuses it.
// `option` "": the parser's message names it already.
template <class Parse>
auto option_value(const std::string& option, const Parse& parse) {
  try {
    return parse();
  } catch (const InputError& e) {
    throw UsageError(option.empty() ? std::string(e.what()) : option + ": " + e.what());
  }
}

// An output file of one format: `path` must end in `extension` (".obj", any case), else a
// UsageError naming the option and the format the command writes (it would write that format
// under another name, which no reader, furrow's included, would take for it).
inline void require_output_extension(const std::string& path, const std::string& extension,
                                     const std::string& format) {
  std::string end =
      path.size() >= extension.size() ? path.substr(path.size() - extension.size()) : std::string();
  for (char& c : end) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (end != extension)
    throw UsageError("-o '" + path + "': expected a file name ending in " + extension + " (" +
                     format + " is what this command writes)");
}

// A default as the user would write it: "0.8", not "0.80000000000000004" (Boost prints
// floating-point defaults with every digit). Use as `->default_value(x, shown(x))`.
template <class T>
std::string shown(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_arithmetic_v<T>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    return std::string(buf, r.ptr);
  } else {
    return std::string(value);
  }
}

// A measure for a log line: `digits` after the point ("12.3").
inline std::string fixed(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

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
int cmd_export(const Args& args);
int cmd_view(const Args& args);
int cmd_batch(const Args& args);
int cmd_cache(const Args& args);
int cmd_preview(const Args& args);
int cmd_smooth(const Args& args);
int cmd_synth(const Args& args);
int cmd_demo(const Args& args);
int cmd_evaluate_jerry(const Args& args);
int cmd_resample(const Args& args);
int cmd_tune(const Args& args);

}  // namespace furrow::tools
