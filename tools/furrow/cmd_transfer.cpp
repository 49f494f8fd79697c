#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "named_args.hpp"
#include "results.hpp"
#include "schedule_options.hpp"
#include "template_option.hpp"
#include "transfer_inputs.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_transfer(const Args& args) {
  po::options_description options("furrow transfer");
  TransferInputs in;
  std::vector<std::string> weight_args, region_args;
  std::string out_dir;
  DeviceOptions dev;
  in.add_options(options);
  options.add_options()  //
      ("weights,w", po::value(&weight_args)->composing(),
       "NAME=W: the expression's weight (additive; those not named are 0); e.g. -w smile=1 -w "
       "brows=0.5")  //
      ("region-weight", po::value(&region_args)->composing(),
       "REGION:NAME=W: the expression's weight in one template region (brow, mouth, cheek, ...), "
       "overriding -w there")  //
      ("output,o", po::value(&out_dir)->required(),
       "folder for normal.exr, normal_ts.exr, mesh.obj and the atlas maps");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow transfer -D NAME=DETAILS.exr... --neutral E0 -e NAME=Ei... "
          "--neutral-correspondence "
          "C0.json -t TARGET --target-landmarks L.json -w NAME=W... -o DIR",
          "furrow transfer -D smile=maps/detail_smile.exr --neutral neutral.obj -e smile=smile.obj "
          "--neutral-correspondence neutral.atlas.json -t identity000.obj --target-landmarks "
          "id0.landmarks.json -w smile=1 -o out"))
    return 0;
  in.finish_parsing();
  const auto names = in.names();
  std::vector<float> weights(names.size(), 0.0f);
  if (weight_args.empty()) throw UsageError("give at least one weight, e.g. -w " + names[0] + "=1");
  std::set<std::string> weighed;
  for (const auto& w : weight_args) {
    const auto [n, value] = parse_named(w, "--weights");
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end())
      throw UsageError("--weights names '" + n +
                       "', which is not among the expressions given (-D)");
    // Not the last of two silently: whether they would add or replace is a guess.
    if (!weighed.insert(n).second)
      throw UsageError("--weights names '" + n + "' twice; give each expression's weight once");
    const auto v = parse_numbers(value, "--weights " + n);
    if (v.size() != 1) throw UsageError("--weights " + n + "=" + value + " is not one number");
    if (!pipeline::is_valid_weight(v[0]))
      throw UsageError("--weights " + n + "=" + value + ": " + pipeline::kWeightExpected);
    weights[std::size_t(it - names.begin())] = v[0];
  }
  parse_region_weights(region_args, names, in.options.region_weights);
  check_regions(in.options.region_weights, load_template(in.template_path));
  pipeline::Job job = in.job(out_dir);
  job.command = "transfer";         // its files are a still's (check_capture_outside_frames)
  pipeline::check_udim_tiles(job);  // before any work, as run, animate and batch

  const auto start = std::chrono::steady_clock::now();
  dev.open();
  job.transfer.numerics = dev.numerics();
  job.transfer.schedule = dev.schedule();
  const ops::Target target(dev.executor());
  const auto callbacks = DeviceOptions::callbacks("transfer");
  callbacks.log(std::to_string(names.size()) + " expression(s) onto " + in.target + " on " +
                dev.runtime().info().name);
  const auto prepared = pipeline::prepare_job(target, job, callbacks);
  std::string wtext;
  for (std::size_t i = 0; i < names.size(); ++i)
    wtext += (i ? "," : "") + names[i] + "=" + shown(weights[i]);
  pipeline::RenderOptions ro;
  ro.transfer = job.transfer;
  ro.output = job.output;
  ro.out_dir = out_dir;
  ro.attributes = {
      {"furrow.command", "transfer"}, {"furrow.target", in.target}, {"furrow.weights", wtext}};
  const auto written = pipeline::render_still(target, prepared.setup, weights, ro);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  callbacks.log("wrote " + std::to_string(written.size()) + " files in " + fixed(seconds, 1) +
                " s (large scale " +
                (prepared.setup.shared_topology ? "by the shared topology" : "through the atlas") +
                ")");
  for (const auto& p : written) results().path(p);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
