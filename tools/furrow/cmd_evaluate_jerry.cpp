// furrow evaluate-jerry: the real-face half of the ground-truth evaluation on a set of sculpted
// expressions (pipeline/sculpt_evaluation.hpp): Jerry the Ogre's by default, or any folder
// with a rest mesh and its expressions.
#include <filesystem>

#include "command.hpp"
#include "furrow/pipeline/sculpt_evaluation.hpp"
#include "named_args.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;

int cmd_evaluate_jerry(const Args& args) {
  po::options_description options("furrow evaluate-jerry");
  std::string data = "../shared/data/jerry", rest = "bs_rest.obj", sigmas = "4,12,36";
  pipeline::SculptEvaluationOptions o;
  o.landmarks = "examples/jerry.landmarks.json";
  o.out_dir = "jerry-evaluation";
  o.size = default_map_size;
  DeviceOptions dev;
  options.add_options()  //
      ("data", po::value(&data)->default_value(data, shown(data)),
       "the folder with the rest mesh and the expressions (every other PREFIX_NAME mesh)")  //
      ("rest", po::value(&rest)->default_value(rest, shown(rest)),
       "the rest mesh's file name in the folder")  //
      ("landmarks", po::value(&o.landmarks)->default_value(o.landmarks, shown(o.landmarks)),
       "the rest mesh's landmark file")  //
      ("output,o", po::value(&o.out_dir)->default_value(o.out_dir, shown(o.out_dir)),
       "folder for the report")                                                       //
      ("size", po::value(&o.size)->default_value(o.size, shown(o.size)), "map size")  //
      ("sigmas", po::value(&sigmas)->default_value(sigmas, shown(sigmas)),
       "detail scales in texels")  //
      ("smooth-time", po::value(&o.smooth_time)->default_value(o.smooth_time, shown(o.smooth_time)),
       "smoothing of the coarse captures")  //
      ("iterations",
       po::value(&o.smooth_iterations)
           ->default_value(o.smooth_iterations, shown(o.smooth_iterations)),
       "smoothing iterations");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow evaluate-jerry [--data DIR] [-o DIR]",
                  "furrow evaluate-jerry --data ../shared/data/jerry -o jerry-evaluation"))
    return 0;
  if (o.size < 64 || o.size > 16384)
    throw UsageError("--size " + shown(o.size) + ", expected 64..16384");
  if (!(o.smooth_time > 0) || o.smooth_iterations < 1)
    throw UsageError("--smooth-time must be > 0 and --iterations >= 1");
  o.sigmas = parse_numbers<float>(sigmas, "--sigmas");
  if (o.sigmas.empty()) throw UsageError("--sigmas is empty; expected e.g. 4,12,36");
  // A data folder mistyped is an error, not a measure skipped with exit 0 (the test that runs
  // this skips where ../shared/data is absent, before it calls furrow).
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(data) / rest, ec))
    throw InputError("--data '" + data + "' holds no rest mesh '" + rest +
                     "' (--rest); expected a folder of sculpts laid out as Jerry's "
                     "(../shared/data/jerry: bs_rest.obj and bs_NAME.obj)");
  const auto sculpts = pipeline::find_sculpts(data, rest);
  dev.open();
  o.numerics = dev.numerics();
  o.schedule = dev.schedule();
  const auto r = pipeline::evaluate_sculpts(ops::Target(dev.executor()), sculpts, o,
                                            DeviceOptions::callbacks("evaluate-jerry").log);
  results().path(r.report);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
