// furrow run JOB.json: the whole chain from meshes (or detail maps) to frames, described by one
// job file (docs/jobs.md, pipeline/job.hpp), paths relative to the job file.
#include <chrono>
#include <cstdlib>

#include "cache_options.hpp"
#include "command.hpp"
#include "frames_in_flight.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/pipeline/batch.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_run(const Args& args) {
  po::options_description options("furrow run");
  std::string job_path, split, frames, udim_tiles, compression, tangents;
  int zip_level = -1;  // not given: the job's
  bool overwrite = false, previews = false;
  CacheOptions cache;
  FramesInFlight frames_in_flight;
  DeviceOptions dev;
  options.add_options()("job", po::value(&job_path)->required(),
                        "the job file (JSON; docs/jobs.md)")  //
      ("split", po::value(&split),
       "the examples' split into large scale and details, instead of the job's examples.split: "
       "auto (their meshes smoothed when they carry detail), smooth or off (docs/method.md 4.1)")  //
      ("frames", frame_range_value(&frames),
       "the frames to make, instead of the job's frames: a range such as 1-100, 1-100x2 or "
       "1,5,9-12 "
       "(docs/sequences.md)")  //
      ("compression", po::value(&compression),
       "the maps' EXR codec, instead of the job's output.compression (zip): zips, rle, piz, "
       "pxr24 or none")  //
      ("zip-level", po::value(&zip_level),
       "zlib's level for zip and zips, instead of the job's output.zip_level: 1 (fastest) to 9 "
       "(smallest)")  //
      ("udim-tiles", po::value(&udim_tiles),
       "the UDIM tiles whose own-UV maps are written, instead of the job's output.udim_tiles: "
       "e.g. 1001 or 1001,1002; all: every tile of the target")  //
      ("tangents", po::value(&tangents),
       "the frames the tangent-space maps are encoded against, instead of the job's "
       "output.tangents: frame (each frame's MikkTSpace) or bind-pose")  //
      ("previews", po::bool_switch(&previews),
       "write each frame's previews (shaded.png, normal_ts.png) though the job's "
       "output.previews is off")  //
      ("overwrite", po::bool_switch(&overwrite),
       "make every frame again, though an earlier run left it complete (docs/jobs.md "
       "\"Resuming\")");
  cache.add_to(options, "$FURROW_CACHE; none when unset");
  frames_in_flight.add_to(options);
  dev.add_to(options);
  po::positional_options_description pos;
  pos.add("job", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow run JOB [device options]",
                  "furrow run examples/ict-to-identity000.json"))
    return 0;
  const auto start = std::chrono::steady_clock::now();
  // Everything the job names is checked before any slow work.
  pipeline::Job job = pipeline::read_job(job_path);
  std::vector<int> run_take_frames;
  job.frames_in_flight = frames_in_flight.checked();
  if (!split.empty()) job.large_scale.mode = pipeline::parse_large_scale_mode(split, "--split");
  // Detail files record the large scale they were taken against, and that is the one used.
  if (!split.empty() && job.has_details())
    DeviceOptions::callbacks("run").log(
        "--split " + split +
        " is not used: every expression has its detail file, which records the large scale it "
        "was extracted against (furrow.large_scale), and that one is used");
  if (!frames.empty()) {
    // The take stays the job's frames: weights.csv lists them all once all are made.
    run_take_frames = pipeline::take_frames(job);
    job.sequence.frames = frames;
  }
  if (!compression.empty())
    job.output.compression =
        option_value("--compression", [&] { return pipeline::frame_compression(compression); });
  if (zip_level != -1 || !compression.empty())
    option_value("--zip-level", [&] {
      if (zip_level != -1) {
        if (zip_level < 1)
          throw InputError("zip level " + std::to_string(zip_level) +
                           ", expected 1 (fastest) to 9 (smallest)");
        job.output.zip_level = zip_level;
      }
      pipeline::check_frame_zip_level(job.output.zip_level, job.output.compression);
    });
  if (!udim_tiles.empty())
    job.transfer.udim_tiles =
        option_value("--udim-tiles", [&] { return mesh::parse_udim_tiles(udim_tiles); });
  if (!tangents.empty())
    job.output.tangents =
        option_value("--tangents", [&] { return pipeline::parse_tangent_basis(tangents); });
  if (previews) job.output.previews = true;
  pipeline::RunJobOptions run;
  run.take_frames = run_take_frames;
  run.cache = cache.resolved(cache_from_environment(), 0);
  run.records = true;
  run.overwrite = overwrite;
  dev.open();
  run.device = opencl::device_kind(dev.runtime().info());
  job.extract.numerics = job.transfer.numerics = dev.numerics();
  job.extract.schedule = job.transfer.schedule = dev.schedule();
  const auto callbacks = DeviceOptions::callbacks("run");
  callbacks.log(job_path + ": " + std::to_string(job.expressions.size()) + " expression(s) onto " +
                job.target + ", on " + dev.runtime().info().name);
  const auto r = pipeline::run_job(ops::Target(dev.executor()), job, callbacks, run);
  callbacks.log(
      std::to_string(r.frames) + " frame(s) in " + r.frames_folder + ": " +
      std::to_string(r.summary.made) + " made" +
      (r.summary.made ? " (" + fixed(r.frames_seconds / double(r.summary.made), 2) + " s a frame)"
                      : std::string()) +
      ", " + std::to_string(r.summary.kept) + " kept from an earlier run; done in " +
      fixed(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1) +
      " s");
  results().path(job.output_folder);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
