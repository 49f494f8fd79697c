#include "command.hpp"

#include <iostream>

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

namespace po = boost::program_options;

bool parse_args(const Args& args, po::options_description& options,
                const po::positional_options_description& positionals, po::variables_map& vm,
                const std::string& usage, const std::string& example) {
  options.add_options()("help,h", "show this help");
  po::store(po::command_line_parser(args).options(options).positional(positionals).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: " << usage << "\n\n" << options << "\nexample:\n  " << example << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

}  // namespace furrow::tools
