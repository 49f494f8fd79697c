#include "command.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>

#include "furrow/error.hpp"
#include "furrow/map/input_limits.hpp"
#include "furrow/pipeline/sequence.hpp"

namespace furrow::tools {

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"devices", "list OpenCL platforms and devices, and the one furrow picks", cmd_devices},
      {"info", "describe map files (EXR, PNG, JPEG): size, channels, windows, ranges", cmd_info},
      {"extract", "example normal maps -> cancelled multi-scale detail maps (EXR)", cmd_extract},
      {"transfer", "detail maps + target face -> its enhanced normal map and deformed mesh",
       cmd_transfer},
      {"animate",
       "detail maps + target + a sequence (keyframes, weight curves, a capture) -> frames",
       cmd_animate},
      {"run", "a job file (JSON): meshes or detail maps -> frames, the whole chain", cmd_run},
      {"export",
       "a job file -> an engine pack: wrinkle maps, region masks, glTF with morph targets and "
       "the take",
       cmd_export},
      {"view", "serve an export's viewer on 127.0.0.1: the target animating with its wrinkles",
       cmd_view},
      {"batch", "a manifest of many takes: shared setups, resumable frames, chunks (Slurm)",
       cmd_batch},
      {"cache", "the setup cache: what it holds, and pruning it to its size", cmd_cache},
      {"preview", "a normal map -> shaded PNG; a detail file -> heat maps of its angle per scale",
       cmd_preview},
      {"smooth", "a detailed mesh -> its coarse shape (mean curvature flow, borders held)",
       cmd_smooth},
      {"synth", "ground-truth faces: an example and a target person, neutral and in expressions",
       cmd_synth},
      {"demo", "the whole method on generated faces, measured against their truth, with a report",
       cmd_demo},
      {"evaluate-jerry", "the ground-truth measures on Jerry the Ogre's sculpted expressions",
       cmd_evaluate_jerry},
      {"normals", "a displacement map -> a normal map (EXR)", cmd_normals},
      {"landmarks", "place a template's landmarks on a new face by aligning a reference face to it",
       cmd_landmarks},
      {"correspond",
       "a face with landmarks -> the template's atlas (traced patches, CGAL parameterization)",
       cmd_correspond},
      {"bake", "a face in the atlas -> normal, support, transfer, region and position maps (EXR)",
       cmd_bake},
      {"resample", "an atlas map -> the same map in a face's own UV layout (EXR)", cmd_resample},
      {"correspond-error",
       "how far two faces of one topology, put into the atlas apart, disagree (mm)",
       cmd_correspond_error},
      {"kernels", "build every kernel for a device, filling the program cache", cmd_kernels},
      {"tune", "measure the fastest exact schedule for a device and write its tuning profile",
       cmd_tune},
  };
  return list;
}

const std::vector<RenamedOption>& renamed_options() {
  // docs/cli.md "Renamed options": one spelling per concept.
  static const std::vector<RenamedOption> list = {
      {"demo", "--out", "-o/--output"},
      {"evaluate-jerry", "--out", "-o/--output"},
      {"extract", "--out", "-o/--output"},
      {"bake", "--like", "--correspondence"},
      {"resample", "--like", "--correspondence"},
      {"correspond", "--like", "--correspondence"},
      {"transfer", "--neutral-like", "--neutral-correspondence"},
      {"animate", "--neutral-like", "--neutral-correspondence"},
      {"transfer", "--target-like", "--target-correspondence"},
      {"animate", "--target-like", "--target-correspondence"},
      {"bake", "-t", "--template (-t is --target)"},
      {"resample", "-t", "--template (-t is --target)"},
      {"correspond", "-t", "--template (-t is --target)"},
      {"correspond-error", "-t", "--template (-t is --target)"},
      {"landmarks", "-t", "--template (-t is --target)"},
      {"extract", "--neutral", "--neutral-map (--neutral is a mesh)"},
      {"extract", "-e", "-m/--expression-map (-e is an expression's mesh)"},
      {"extract", "--expression", "-m/--expression-map (--expression is an expression's mesh)"},
      {"bake", "--tangent", "--tangent-map"},
      {"bake", "--storage", "--file-precision (--storage is the device's numerics)"},
      {"resample", "--storage", "--file-precision (--storage is the device's numerics)"},
      {"normals", "--storage", "--file-precision (--storage is the device's numerics)"},
  };
  return list;
}

namespace po = boost::program_options;

namespace {

// A --frames option's notifier (a function, not a lambda: GCC 12 warns of a copy of boost::function
// from an empty lambda as uninitialized).
void check_frame_range(const std::string& v) {
  if (v.find_first_not_of(" \t") == std::string::npos)
    throw UsageError(
        "--frames is empty; expected a frame range such as 1-100, 1-100x2 or "
        "1,5,9-12");
  option_value("", [&] { return pipeline::parse_frame_range(v, "--frames"); });
}

}  // namespace

po::typed_value<std::string>* frame_range_value(std::string* target) {
  return po::value(target)->notifier(&check_frame_range);
}

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = c == '-' ? '_' : char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// The option name as typed: "--out" of "--out=x", "-t" of "-tfoo".
std::string spelled(const std::string& arg) {
  if (arg.rfind("--", 0) == 0) return arg.substr(0, arg.find('='));
  return arg.substr(0, 2);
}

[[noreturn]] void refuse_renamed(const std::string& command, const std::string& option) {
  for (const auto& r : renamed_options())
    if ((!*r.command || command == r.command) && option == r.old_spelling)
      throw UsageError(option + " was renamed: use " + r.new_spelling + " (see furrow " + command +
                       " --help)");
  throw UsageError("unknown option " + option + " (see furrow " + command + " --help)");
}

}  // namespace

bool parse_args(const Args& args, po::options_description& options,
                const po::positional_options_description& positionals, po::variables_map& vm,
                const std::string& usage, const std::string& example) {
  // "furrow demo [--output DIR]" -> "demo"
  const std::string command = usage.substr(7, usage.find(' ', 7) - 7);
  options.add_options()("help,h", "show this help")  //
      ("limits", po::value<std::string>(),
       ("the largest sizes taken from input files, checked before memory is reserved, e.g. "
        "texels=1e9,frames=100000 (docs/cli.md \"Input limits\"; defaults: " +
        map::to_string(map::InputLimits{}) + ")")
           .c_str());
  std::vector<std::string> positional_keys;
  for (unsigned i = 0; i < positionals.max_total_count() && i < 16; ++i) {
    const std::string& key = positionals.name_for_position(i);
    if (positional_keys.empty() || positional_keys.back() != key) positional_keys.push_back(key);
  }
  const auto is_positional = [&](const std::string& key) {
    return std::find(positional_keys.begin(), positional_keys.end(), key) != positional_keys.end();
  };
  // Arguments are arguments: `--mesh FILE` for a positional MESH is refused.
  for (const auto& a : args) {
    if (a == "--") break;
    if (a.rfind("--", 0) == 0 && is_positional(spelled(a).substr(2)))
      throw UsageError(upper(spelled(a).substr(2)) + " is an argument, not an option: give it " +
                       "without " + spelled(a) + " (see furrow " + command + " --help)");
  }
  const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
  try {
    po::store(
        po::command_line_parser(args).options(options).positional(positionals).style(style).run(),
        vm);
  } catch (const po::unknown_option& e) {
    refuse_renamed(command, e.get_option_name());
  } catch (const po::too_many_positional_options_error&) {
    throw UsageError("too many arguments: usage: " + usage + " (see furrow " + command +
                     " --help)");
  }
  // Every number an option takes is finite: "--strength nan" or "--threshold inf" would change
  // the results silently (a NaN compares false with every bound).
  for (const auto& [key, value] : vm) {
    if (value.defaulted()) continue;
    double v = 0;
    if (const auto* d = boost::any_cast<double>(&value.value()))
      v = *d;
    else if (const auto* f = boost::any_cast<float>(&value.value()))
      v = double(*f);
    else
      continue;
    if (!std::isfinite(v))
      throw UsageError("--" + key + " " + std::to_string(v) +
                       ": expected a finite number (see furrow " + command + " --help)");
  }
  // Before any input is read.
  if (vm.count("limits"))
    map::set_input_limits(map::parse_input_limits(vm["limits"].as<std::string>()));
  if (vm.count("help")) {
    po::options_description shown_options("options");
    std::string arguments;
    for (const auto& o : options.options()) {
      if (!is_positional(o->long_name())) {
        shown_options.add(o);
        continue;
      }
      std::string line = "  " + upper(o->long_name());
      line.resize(std::max<std::size_t>(line.size() + 2, 24), ' ');
      arguments += line + o->description() + "\n";
    }
    std::cout << "usage: " << usage << "\n\n";
    if (!arguments.empty()) std::cout << "arguments:\n" << arguments << "\n";
    std::cout << shown_options << "\nexample:\n  " << example << "\n";
    return false;
  }
  try {
    po::notify(vm);
  } catch (const po::required_option& e) {
    std::string name = e.get_option_name();  // "--mesh"
    while (!name.empty() && name[0] == '-') name.erase(0, 1);
    if (is_positional(name))
      throw UsageError("missing argument " + upper(name) + " (see furrow " + command + " --help)");
    throw UsageError("missing option " + e.get_option_name() + " (see furrow " + command +
                     " --help)");
  }
  return true;
}

}  // namespace furrow::tools
