// furrow demo: the whole method on faces it makes itself, measured against their truth, with
// a report (pipeline/demo.hpp). The README's main job.
#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/pipeline/demo.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_demo(const Args& args) {
  po::options_description options("furrow demo");
  std::string out_dir = "furrow-demo";
  int size = default_map_size;
  std::string frame_range = "1-8";
  bool no_animation = false;
  DeviceOptions dev;
  options.add_options()  //
      ("output,o", po::value(&out_dir)->default_value(out_dir, shown(out_dir)),
       "folder for the faces, outputs and report")  //
      ("size", po::value(&size)->default_value(size, shown(size)),
       "map size (atlas and the target's own UVs)")  //
      ("frames", po::value(&frame_range)->default_value(frame_range, shown(frame_range)),
       "frames of the short animation, e.g. 1-8 (each expression in turn across them)")  //
      ("no-animation", po::bool_switch(&no_animation), "skip the short animation");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow demo [-o DIR] [--size N] [--frames RANGE]",
                  "furrow demo -o demo --size 1024"))
    return 0;
  if (size < 128 || size > 8192) throw UsageError("--size must be 128..8192");
  if (frame_range.find_first_not_of("0123456789") == std::string::npos)
    throw UsageError("--frames " + frame_range +
                     ": --frames is a range now, e.g. 1-8, as in furrow animate (was a count); "
                     "--no-animation for none");
  const std::vector<int> frames = no_animation ? std::vector<int>{} : option_value("", [&] {
    return pipeline::parse_frame_range(frame_range, "--frames");
  });
  if (frames.size() > 1000)
    throw UsageError("--frames " + frame_range + ": " + std::to_string(frames.size()) +
                     " frames, expected at most 1000");
  dev.open();
  pipeline::DemoOptions o;
  o.out_dir = out_dir;
  o.size = size;
  o.frames = frames;
  o.numerics = dev.numerics();
  o.schedule = dev.schedule();
  o.device_name = dev.runtime().info().name;
  const auto callbacks = DeviceOptions::callbacks("demo");
  const auto r = pipeline::run_demo(ops::Target(dev.executor()), o, callbacks.log,
                                    {callbacks.progress, callbacks.cancelled, {}});
  results().path(r.report);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
