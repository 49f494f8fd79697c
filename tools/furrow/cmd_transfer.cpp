#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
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
  const std::string command = "furrow transfer";
  in.finish_parsing(command);
  const auto names = in.names();
  std::vector<float> weights(names.size(), 0.0f);
  if (weight_args.empty())
    throw UsageError(command + ": give at least one weight, e.g. -w " + names[0] + "=1");
  for (const auto& w : weight_args) {
    const auto [n, value] = parse_named(w, command + ": --weights");
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end())
      throw UsageError(command + ": --weights names '" + n +
                       "', which is not among the expressions given (-D)");
    const auto v = parse_numbers(value, command + ": --weights " + n);
    if (v.size() != 1)
      throw UsageError(command + ": --weights " + n + "=" + value + " is not one number");
    weights[std::size_t(it - names.begin())] = v[0];
  }
  parse_region_weights(region_args, names, command, in.options.region_weights);

  const auto start = std::chrono::steady_clock::now();
  dev.open();
  auto loaded = [&] {
    // The template's regions are checked before the slow loading.
    const auto t = load_template(in.template_path);
    check_regions(in.options.region_weights, t, command);
    return in.load(command);
  }();
  in.options.numerics = dev.numerics();
  in.options.schedule = dev.schedule();
  std::fprintf(stderr, "furrow transfer: %zu expression(s) onto %s, %s form, on %s\n", names.size(),
               in.target.c_str(), loaded.form.c_str(), dev.runtime().info().name.c_str());
  const auto r =
      pipeline::transfer_frame(ops::Target(dev.executor()), loaded.setup, weights, in.options);

  std::string wtext;
  for (std::size_t i = 0; i < names.size(); ++i)
    wtext += (i ? "," : "") + names[i] + "=" + std::to_string(weights[i]);
  auto output = in.output;
  output.padding = in.options.padding;
  output.attributes = {{"furrow.version", FURROW_VERSION},
                       {"furrow.command", "transfer"},
                       {"furrow.target", in.target},
                       {"furrow.weights", wtext},
                       {"furrow.template", loaded.face_template->name}};
  const auto written =
      pipeline::write_frame(out_dir, -1, loaded.setup.target, r, output, &loaded.setup.skin);
  const auto file = [&](const char* name) {
    return (std::filesystem::path(out_dir) / name).string();
  };
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  w.attributes = output.attributes;
  w.attributes["furrow.space"] = "object space, atlas";
  map::write_exr(file("normal_atlas.exr"), r.normal_atlas, w);
  map::write_exr(file("large_scale_atlas.exr"), r.large_scale_atlas, w);
  if (!r.normal_own.empty())
    map::write_png(file("normal.png"), r.normal_own, 8, map::Encoding::normal);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "wrote %zu files to %s (normal_atlas.exr, large_scale_atlas.exr, normal.png",
               written.size() + 3, out_dir.c_str());
  for (const auto& p : written)
    std::fprintf(stderr, ", %s", std::filesystem::path(p).filename().c_str());
  std::fprintf(stderr, ") in %.1f s (large scale %s)\n", seconds,
               loaded.setup.shared_topology ? "by the shared topology" : "through the atlas");
  for (const auto& p : written) results().path(p);
  results().path(file("normal_atlas.exr"));
  results().path(file("large_scale_atlas.exr"));
  if (!r.normal_own.empty()) results().path(file("normal.png"));
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
