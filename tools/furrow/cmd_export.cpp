// furrow export JOB.json: the job's target as an engine takes it (pipeline/engine_pack.hpp):
// wrinkle maps of grouped expressions, region masks, the base normal map, pack.json, the take's
// curves, and target.glb with the expressions as morph targets animated by the take; then the
// real-time blend measured against furrow's exact frames.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "cache_options.hpp"
#include "command.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/pipeline/engine_pack.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "furrow/pipeline/viewer.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_export(const Args& args) {
  po::options_description options("furrow export");
  std::string job_path, out_dir, green, format = "png", frames;
  int size = 0, evaluate = 8;
  double wrinkle_degrees = 2.0, region_share = 0.95;
  CacheOptions cache;
  DeviceOptions dev;
  options.add_options()("job", po::value(&job_path)->required(),
                        "the job file (JSON; docs/jobs.md)")  //
      ("output,o", po::value(&out_dir),
       "folder for the pack (default: the job's output folder's export/)")  //
      ("size", po::value(&size)->default_value(size, "the job's own-UV size"),
       "texels of the pack's maps, 128..8192")  //
      ("green", po::value(&green)->default_value(green, "the job's output.green, y+"),
       "tangent-space green axis: y+ (OpenGL, Blender, glTF) or y- (DirectX, Unreal)")  //
      ("format", po::value(&format)->default_value(format, shown(format)),
       "the maps' files: png (16-bit) or exr (half)")  //
      ("frames", frame_range_value(&frames),
       "the take's frames, instead of the job's frames: a range such as 1-100 "
       "(docs/sequences.md)")  //
      ("evaluate", po::value(&evaluate)->default_value(evaluate, shown(evaluate)),
       "frames of the take, spread over it, on which the real-time blend is measured against "
       "furrow's exact frames (0: none)")  //
      ("wrinkle-degrees", po::value(&wrinkle_degrees)->default_value(wrinkle_degrees, "2"),
       "a texel is an expression's wrinkle where its full-weight map leaves the base by more")  //
      ("region-share", po::value(&region_share)->default_value(region_share, "0.95"),
       "an expression is masked by the fewest regions holding this share of its wrinkles");
  cache.add_to(options, "$FURROW_CACHE; none when unset");
  dev.add_to(options);
  po::positional_options_description pos;
  pos.add("job", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow export JOB [-o DIR] [device options]",
                  "furrow export examples/ict-to-identity000.json -o pack"))
    return 0;
  const auto start = std::chrono::steady_clock::now();
  // Every option and everything the job names is checked before any slow work.
  if (vm.count("size") && !vm["size"].defaulted() && (size < 128 || size > 8192))
    throw UsageError("--size " + std::to_string(size) + ": expected 128..8192");
  if (evaluate < 0)
    throw UsageError("--evaluate " + std::to_string(evaluate) + ": expected 0 or more");
  if (!(wrinkle_degrees > 0 && wrinkle_degrees < 90))
    throw UsageError("--wrinkle-degrees " + std::to_string(wrinkle_degrees) + ": expected 0..90");
  if (!(region_share > 0 && region_share <= 1))
    throw UsageError("--region-share " + number_text(region_share) + ": expected (0, 1]");
  pipeline::EnginePackOptions pack_options;
  pack_options.size = size;
  pack_options.wrinkle_degrees = wrinkle_degrees;
  pack_options.region_share = region_share;
  if (!green.empty())
    pack_options.green = option_value("--green", [&] { return mesh::parse_green_axis(green); });
  const pipeline::PackFormat pack_format =
      option_value("--format", [&] { return pipeline::parse_pack_format(format); });
  pipeline::Job job = pipeline::read_job(job_path);
  pipeline::check_udim_tiles(job);
  job.command = "export";
  if (green.empty()) pack_options.green = job.output.green;
  if (!frames.empty()) job.sequence.frames = frames;
  if (out_dir.empty()) out_dir = (std::filesystem::path(job.output_folder) / "export").string();
  // A folder that cannot be made is said before the slow work, not after it; one made here is
  // removed again if the export fails before writing into it.
  std::error_code ec;
  const bool made_here = !std::filesystem::exists(out_dir, ec);
  map::make_output_folder(out_dir, "furrow export");
  struct EmptyFolderGoes {
    std::string folder;
    bool armed;
    ~EmptyFolderGoes() {
      std::error_code ignored;
      if (armed && std::filesystem::is_empty(folder, ignored) && !ignored)
        std::filesystem::remove(folder, ignored);
    }
  } empty_folder_goes{out_dir, made_here};
  pipeline::RunJobOptions run;
  run.cache = cache.resolved(cache_from_environment(), 0);
  dev.open();
  run.device = opencl::device_kind(dev.runtime().info());
  job.extract.numerics = job.transfer.numerics = dev.numerics();
  job.extract.schedule = job.transfer.schedule = dev.schedule();
  const auto callbacks = DeviceOptions::callbacks("export");
  const ops::Target target(dev.executor());
  const pipeline::PreparedJob prepared = pipeline::prepare_job_cached(target, job, callbacks, run);
  const pipeline::LoadedSequence take = pipeline::job_sequence(job, prepared.setup, callbacks);
  if (!take.capture.empty())
    throw InputError(job_path +
                     ": the take is a capture, whose large scale is its own meshes "
                     "rather than the expressions' morph targets; expected keyframes, "
                     "weight curves or fixed weights");
  const auto& seq = take.sequence;
  if (!seq.regions.empty())
    throw InputError(job_path + ": the take weighs regions apart (" + seq.source +
                     "), which a morph-target animation cannot carry; expected one weight per "
                     "expression and frame");

  callbacks.log(std::to_string(prepared.setup.names.size()) + " expression(s) at full weight, in " +
                job.target + "'s own UVs");
  const pipeline::EnginePack pack = pipeline::make_engine_pack(target, prepared.setup, job.transfer,
                                                               pack_options, callbacks.progress);
  std::string groups;
  for (std::size_t k = 0; k < pack.members.size(); ++k) {
    groups += (k ? "; " : "") + std::string("wrinkle_") + std::to_string(k) + ":";
    for (std::size_t e : pack.members[k]) groups += " " + pack.expressions[e].name;
  }
  callbacks.log(std::to_string(pack.expressions.size()) + " expressions in " +
                std::to_string(pack.wrinkle_maps.size()) + " wrinkle maps (" + groups + ")");

  std::vector<int> measured;
  const std::size_t n = std::min<std::size_t>(std::size_t(evaluate), seq.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = n == 1 ? seq.size() / 2 : i * (seq.size() - 1) / (n - 1);
    if (measured.empty() || measured.back() != seq.frames[at]) measured.push_back(seq.frames[at]);
  }
  std::map<int, map::Map> exact;
  const pipeline::PackEvaluation ev = pipeline::evaluate_engine_pack(
      target, prepared.setup, job.transfer, pack, pack_options, seq, measured, callbacks.progress,
      [&](int frame, map::Map&& m) { exact[frame] = std::move(m); });
  if (!ev.frames.empty())
    callbacks.log(
        "real-time blend against the exact frames on " + std::to_string(ev.frames.size()) +
        " frame(s): face mean " + fixed(ev.face.mean_degrees, 3) + " deg, 95th percentile " +
        fixed(ev.face.p95_degrees, 3) + " deg; wrinkle texels mean " +
        fixed(ev.wrinkles.mean_degrees, 3) + " deg, 95th percentile " +
        fixed(ev.wrinkles.p95_degrees, 3) + " deg; largest " + fixed(ev.face.max_degrees, 1) +
        " deg, at frame " + std::to_string(ev.face.max_at.frame) + ", tile " +
        std::to_string(ev.face.max_at.tile) + ", texel (" + std::to_string(ev.face.max_at.x) +
        ", " + std::to_string(ev.face.max_at.y) + ")");
  const std::string target_name = std::filesystem::path(job.target).stem().string();
  auto written =
      pipeline::write_engine_pack(out_dir, pack, prepared.setup, seq, ev, pack_format, target_name);
  std::string no_viewer;
  const auto viewer = pipeline::write_viewer(out_dir, pack, seq, exact, target_name, no_viewer);
  written.insert(written.end(), viewer.begin(), viewer.end());
  if (!no_viewer.empty())
    callbacks.log("warning: " + no_viewer);
  else
    callbacks.log("the viewer: furrow view " + out_dir);
  for (const auto& f : written) results().path(f);
  callbacks.log(
      std::to_string(written.size()) + " files in " + out_dir + "; done in " +
      fixed(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1) +
      " s");
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
