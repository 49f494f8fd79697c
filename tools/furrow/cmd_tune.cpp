// furrow tune: the schedule (and, when asked, the numerics) for the chosen device, measured on
// the real kernels and checked against the CPU reference, written as that device's profile.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "command.hpp"
#include "results.hpp"

#include <nlohmann/json.hpp>
#include "furrow/error.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/tune.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

namespace {
std::string list(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return "{" + s + "}";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}
}  // namespace

int cmd_tune(const Args& args) {
  po::options_description options("furrow tune");
  DeviceOptions dev;
  pipeline::TuneOptions opt;
  bool numerics = false, dry_run = false;
  std::string profile_file;
  dev.add_to(options);
  options.add_options()  //
      ("size", po::value(&opt.map_size)->default_value(opt.map_size, shown(opt.map_size)),
       "the workload's map, texels a side")  //
      ("repeats", po::value(&opt.repeats)->default_value(opt.repeats, shown(opt.repeats)),
       "timed runs per candidate (their median counts)")  //
      ("exhaustive", po::bool_switch(&opt.exhaustive),
       "try every schedule (default: a coordinate search, each axis in turn)")  //
      ("numerics", po::bool_switch(&numerics),
       "also try every storage precision and blur algorithm, each held to its accuracy bound")  //
      ("profile", po::value(&profile_file),
       "the profile file to write (default: $FURROW_PROFILES, else "
       "$XDG_CONFIG_HOME/furrow/profiles.json, else ~/.config/furrow/profiles.json)")  //
      ("dry-run", po::bool_switch(&dry_run), "measure and print, write no profile");
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm, "furrow tune [--size N] [--numerics] [options]",
                  "furrow tune --device cpu --size 2048"))
    return 0;
  if (dev.tile_size || dev.work_group_size != -1 || dev.texels_per_item || !dev.storage.empty() ||
      !dev.blur.empty())
    throw UsageError(
        "--tile-size, --work-group, --texels-per-item, --storage and --blur are what "
        "it searches; give none of them");
  if (profile_file.empty()) profile_file = ops::profile_path();
  if (profile_file.empty() && !dry_run)
    throw UsageError("$FURROW_PROFILES is off: pass --profile FILE or --dry-run");
  // The profiles it adds to are read now, so that a file it cannot take back is said before the
  // minutes of measuring, not after them.
  if (!dry_run) (void)ops::read_profiles(profile_file);
  dev.open();
  const auto& info = dev.runtime().info();
  const auto space = pipeline::tune_space(info.max_work_group_size, opt.map_size, numerics);

  std::fprintf(stderr, "furrow tune: %s (%s, driver %s)\n", info.name.c_str(),
               info.platform_name.c_str(), info.driver_version.c_str());
  std::fprintf(stderr,
               "search space: tile size %s x work-group %s x texels per work-item %s = %zu "
               "schedules; %s\n",
               list(space.tile_sizes).c_str(), list(space.work_group_sizes).c_str(),
               list(space.texels_per_item).c_str(), space.schedule_count(),
               opt.exhaustive ? "trying all" : "coordinate search (each axis in turn, twice)");
  std::fprintf(stderr, "numerics: %s\n",
               numerics
                   ? "storage {float, half} x blur {auto, direct, box5}, each held to its bound"
                   : "the built-in ones (float, auto); --numerics to search them too");
  const auto sigmas = pipeline::default_sigmas(opt.map_size);
  std::fprintf(stderr,
               "workload: a %d x %d skin-like normal map on an elliptic chart: blur at sigmas",
               opt.map_size, opt.map_size);
  for (float s : sigmas) std::fprintf(stderr, " %g", s);
  std::fprintf(stderr,
               ", build_detail at each scale, blend of 2 (log), compose, apply; %d timed runs "
               "each, after one untimed\n",
               opt.repeats);
  std::fprintf(stderr,
               "bounds (deg): schedules max %g in float storage, %g in half; other numerics "
               "p99.9 %g inside the chart, %g at its border\n\n",
               pipeline::TuneBounds{}.schedule_float_max, pipeline::TuneBounds{}.schedule_half_max,
               pipeline::TuneBounds{}.numerics_inner_p999,
               pipeline::TuneBounds{}.numerics_border_p999);
  std::fprintf(stderr, "%6s %6s %5s  %-12s %9s %8s %8s  %9s %9s %14s\n", "tile", "group", "tpi",
               "numerics", "median ms", "min", "max", "err max", "err p99.9", "bound in/edge");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = pipeline::tune(dev.executor(), space, opt, [](const pipeline::TuneCandidate& c) {
    std::fprintf(stderr, "%s\n", pipeline::format_tune_row(c).c_str());
  });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::fprintf(stderr, "\n%zu candidates in %.0f s\n", r.tried.size(), secs);
  std::fprintf(
      stderr,
      "| | tile | work-group | texels/item | numerics | median ms |\n|---|---|---|---|---|---|\n");
  for (const auto* c : {&r.built_in, &r.best})
    std::fprintf(stderr, "| %s | %d | %d | %d | %s | %.1f |\n",
                 c == &r.built_in ? "built-in" : "tuned", c->schedule.tile_size,
                 c->schedule.work_group_size, c->schedule.texels_per_item,
                 pipeline::numerics_name(c->numerics).c_str(), c->median_ms);
  std::fprintf(stderr, "speed-up: %.2fx\n", r.built_in.median_ms / r.best.median_ms);

  const auto candidate_json = [&](const pipeline::TuneCandidate& c) {
    return nlohmann::json{{"tile_size", c.schedule.tile_size},
                          {"work_group_size", c.schedule.work_group_size},
                          {"texels_per_item", c.schedule.texels_per_item},
                          {"storage", map::to_string(c.numerics.storage)},
                          {"blur", ops::to_string(c.numerics.blur)},
                          {"median_ms", c.median_ms},
                          {"min_ms", c.min_ms},
                          {"max_ms", c.max_ms},
                          {"schedule_error_max_deg", c.schedule_error_max},
                          {"schedule_error_p999_deg", c.schedule_error_p999},
                          {"accepted", c.accepted},
                          {"rejected_because", c.rejected_because}};
  };
  nlohmann::json tried = nlohmann::json::array();
  for (const auto& c : r.tried) tried.push_back(candidate_json(c));
  results().set("device", info.name);
  results().set("map_size", opt.map_size);
  results().set("seconds", secs);
  results().set("candidates", tried);
  results().set("built_in", candidate_json(r.built_in));
  results().set("best", candidate_json(r.best));
  results().set("speed_up", r.built_in.median_ms / r.best.median_ms);
  if (dry_run) return 0;
  ops::TuningProfile p;
  p.key = ops::DeviceKey::of(info);
  p.schedule = r.best.schedule;
  if (numerics) p.numerics = r.best.numerics;
  p.record = {utc_now(), FURROW_VERSION, opt.map_size, r.built_in.median_ms, r.best.median_ms};
  ops::write_profile(profile_file, p);
  results().set("profile", profile_file);
  results().path(profile_file);
  return 0;
}

}  // namespace furrow::tools
