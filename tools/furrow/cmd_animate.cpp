#include <chrono>

#include "command.hpp"
#include "frames_in_flight.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "results.hpp"
#include "schedule_options.hpp"
#include "sequence_source.hpp"
#include "transfer_inputs.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_animate(const Args& args) {
  po::options_description options("furrow animate");
  TransferInputs in;
  SequenceSource seq;
  std::string out_dir;
  FramesInFlight frames_in_flight;
  DeviceOptions dev;
  in.add_options(options);
  seq.add_options(options);
  options.add_options()  //
      ("output,o", po::value(&out_dir)->required(),
       "folder for normal.NNNN.exr, normal_ts.NNNN.exr, mesh.NNNN.obj and weights.csv");
  frames_in_flight.add_to(options);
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
                  "--target-correspondence id0.atlas.json --curves take.csv --name-map "
                  "arkit.json --fps 30 --frames 1-100 -o frames"))
    return 0;
  in.finish_parsing();
  pipeline::Job job = in.job(out_dir);
  job.sequence = seq.checked();
  job.command = "animate";
  job.frames_in_flight = frames_in_flight.checked();
  const auto start = std::chrono::steady_clock::now();
  dev.open();
  job.transfer.numerics = dev.numerics();
  job.transfer.schedule = dev.schedule();
  const auto callbacks = DeviceOptions::callbacks("animate");
  callbacks.log(std::to_string(job.expressions.size()) + " expression(s) onto " + job.target +
                " on " + dev.runtime().info().name);
  const auto r = pipeline::run_job(ops::Target(dev.executor()), job, callbacks);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  callbacks.log("wrote " + std::to_string(r.frames) + " frame(s) to " + out_dir + " in " +
                fixed(seconds, 1) + " s (" + fixed(double(r.frames) / r.frames_seconds, 2) +
                " frames/s over the frames)");
  results().path(out_dir);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
