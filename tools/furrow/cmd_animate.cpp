#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "frame_loop.hpp"
#include "furrow/error.hpp"
#include "results.hpp"
#include "schedule_options.hpp"
#include "sequence_source.hpp"
#include "template_option.hpp"
#include "transfer_inputs.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_animate(const Args& args) {
  po::options_description options("furrow animate");
  TransferInputs in;
  SequenceSource seq;
  std::string out_dir;
  DeviceOptions dev;
  in.add_options(options);
  seq.add_options(options);
  options.add_options()  //
      ("output,o", po::value(&out_dir)->required(),
       "folder for normal.NNNN.exr, normal_ts.NNNN.exr, mesh.NNNN.obj and weights.csv");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm,
                  "furrow animate -D NAME=DETAILS.exr... --neutral E0 -e NAME=Ei... "
                  "--neutral-correspondence C0.json -t TARGET --target-landmarks L.json "
                  "(--keyframes K.json | --curves C.csv [--name-map M.json] | --capture "
                  "frame.####.obj) [--frames 1-100] -o DIR",
                  "furrow animate -D smile=detail_smile.exr --neutral neutral.obj -e "
                  "smile=smile.obj --neutral-correspondence neutral.atlas.json -t id0.obj "
                  "--target-correspondence "
                  "id0.atlas.json --curves take.csv --name-map arkit.json --fps 30 --frames "
                  "1-100 -o frames"))
    return 0;
  const std::string command = "furrow animate";
  in.finish_parsing(command);
  const auto start = std::chrono::steady_clock::now();
  dev.open();
  auto loaded = in.load(command);
  in.options.numerics = dev.numerics();
  in.options.schedule = dev.schedule();
  const auto source = seq.load(loaded.setup, command);
  const auto& s = source.sequence;
  for (const auto& w : s.warnings)
    std::fprintf(stderr, "%s: warning: %s\n", command.c_str(), w.c_str());
  std::fprintf(stderr,
               "furrow animate: %zu frame(s) (%d-%d at %g fps) from %s onto %s, %s form, on %s\n",
               s.size(), s.frames.front(), s.frames.back(), s.fps, s.source.c_str(),
               in.target.c_str(), loaded.form.c_str(), dev.runtime().info().name.c_str());
  FrameLoop loop;
  loop.setup = &loaded.setup;
  loop.options = in.options;
  loop.output = in.output;
  loop.command = command;
  loop.target_path = in.target;
  loop.out_dir = out_dir;
  const ops::Target target(dev.executor());
  const double frames_seconds = render_frames(target, loop, source);
  if (in.output.previews) {
    const auto sheet = (std::filesystem::path(out_dir) / "sheet.png").string();
    write_preview_sheet(target, loop, loaded.setup.names, sheet);
    std::fprintf(stderr, "%s: preview sheet %s\n", command.c_str(), sheet.c_str());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "wrote %zu frame(s) to %s in %.1f s (%.2f frames/s over the frames)\n",
               s.size(), out_dir.c_str(), seconds, double(s.size()) / frames_seconds);
  results().path(out_dir);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
