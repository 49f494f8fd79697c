#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "atlas_source.hpp"
#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "named_args.hpp"
#include "schedule_options.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_transfer(const Args& args) {
  po::options_description options("furrow transfer");
  std::vector<std::string> detail_args, expression_args, weight_args, region_args;
  std::string neutral_path, target_path, out_dir, template_path, gains, blend = "log";
  AtlasSource neutral_src, target_src;
  pipeline::TransferOptions to;
  double feather_mm = 5.0, unit_mm = 10.0;
  DeviceOptions dev;
  options.add_options()  //
      ("details,D", po::value(&detail_args)->composing(),
       "NAME=FILE: an expression's detail maps (furrow extract)")                         //
      ("neutral", po::value(&neutral_path)->required(), "the examples' neutral mesh E0")  //
      ("expression,e", po::value(&expression_args)->composing(),
       "NAME=FILE: the expression's mesh Ei (E0's topology)")                                    //
      ("neutral-landmarks", po::value(&neutral_src.landmarks), "E0's landmark file")             //
      ("neutral-like", po::value(&neutral_src.like), "E0's correspondence (furrow correspond)")  //
      ("target,t", po::value(&target_path)->required(), "the target face F, neutral")            //
      ("target-landmarks", po::value(&target_src.landmarks), "F's landmark file")                //
      ("target-like", po::value(&target_src.like), "F's correspondence")                         //
      ("weights,w", po::value(&weight_args)->composing(),
       "NAME=W: the expression's weight (additive; those not named are 0); e.g. -w smile=1 -w "
       "brows=0.5")  //
      ("region-weight", po::value(&region_args)->composing(),
       "REGION:NAME=W: the expression's weight in one template region (brow, mouth, cheek, ...), "
       "overriding -w there")                                                    //
      ("gain", po::value(&gains), "per-scale gain, finest first, e.g. 1,1.5,1")  //
      ("blend", po::value(&blend)->default_value(blend),
       "log (additive) or nlerp (the paper's)")  //
      ("own-size", po::value(&to.own_size)->default_value(0),
       "size of the target's own-UV map (0: the details')")  //
      ("feather-mm", po::value(&feather_mm)->default_value(feather_mm),
       "transfer weight feathering (mm)")                                                    //
      ("unit-mm", po::value(&unit_mm)->default_value(unit_mm), "millimetres per mesh unit")  //
      ("output,o", po::value(&out_dir)->required(),
       "folder for normal.exr, normal_atlas.exr, mesh.obj")  //
      ("template", po::value(&template_path), "face template JSON (default: the built-in face68)");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow transfer -D NAME=DETAILS.exr... --neutral E0 -e NAME=Ei... --neutral-like "
          "C0.json "
          "-t TARGET --target-landmarks L.json -w NAME=W... -o DIR",
          "furrow transfer -D smile=maps/detail_smile.exr --neutral neutral.obj -e smile=smile.obj "
          "--neutral-like neutral.atlas.json -t identity000.obj --target-landmarks "
          "id0.landmarks.json "
          "-w smile=1 -o out"))
    return 0;
  if (detail_args.empty())
    throw UsageError("furrow transfer: give the expressions' detail maps with -D NAME=FILE");
  std::map<std::string, std::string> details, expressions;
  std::vector<std::string> names;
  for (const auto& d : detail_args) {
    const auto [n, f] = parse_named(d, "furrow transfer: --details");
    if (!details.emplace(n, f).second)
      throw UsageError("furrow transfer: --details names '" + n + "' twice");
    names.push_back(n);
  }
  for (const auto& e : expression_args) {
    const auto [n, f] = parse_named(e, "furrow transfer: --expression");
    if (!details.count(n))
      throw UsageError("furrow transfer: --expression '" + n + "' has no detail maps (-D " + n +
                       "=FILE)");
    expressions[n] = f;
  }
  for (const auto& n : names)
    if (!expressions.count(n))
      throw UsageError("furrow transfer: expression '" + n + "' has no mesh (-e " + n + "=FILE)");
  std::vector<float> weights(names.size(), 0.0f);
  if (weight_args.empty())
    throw UsageError("furrow transfer: give at least one weight, e.g. -w " + names[0] + "=1");
  for (const auto& w : weight_args) {
    const auto [n, value] = parse_named(w, "furrow transfer: --weights");
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end())
      throw UsageError("furrow transfer: --weights names '" + n +
                       "', which is not among the expressions given (-D)");
    const auto v = parse_numbers(value, "furrow transfer: --weights " + n);
    if (v.size() != 1)
      throw UsageError("furrow transfer: --weights " + n + "=" + value + " is not one number");
    weights[std::size_t(it - names.begin())] = v[0];
  }
  for (const auto& rw : region_args) {
    const auto colon = rw.find(':');
    if (colon == std::string::npos || colon == 0)
      throw UsageError("furrow transfer: --region-weight \"" + rw + "\" is not REGION:NAME=W");
    const std::string region = rw.substr(0, colon);
    const auto [n, value] =
        parse_named(rw.substr(colon + 1), "furrow transfer: --region-weight " + region);
    if (std::find(names.begin(), names.end(), n) == names.end())
      throw UsageError("furrow transfer: --region-weight names '" + n +
                       "', which is not among the expressions given (-D)");
    const auto v = parse_numbers(value, "furrow transfer: --region-weight " + region + ":" + n);
    if (v.size() != 1)
      throw UsageError("furrow transfer: --region-weight " + rw + " is not one number");
    to.region_weights[region][n] = v[0];
  }
  if (!gains.empty()) to.gains = parse_numbers(gains, "furrow transfer: --gain");
  to.mode = ops::parse_blend_mode(blend);
  if (!(unit_mm > 0) || !(feather_mm >= 0))
    throw UsageError("furrow transfer: --unit-mm must be > 0 and --feather-mm >= 0");
  to.feather = feather_mm / unit_mm;

  const auto start = std::chrono::steady_clock::now();
  dev.open();
  const mesh::FaceTemplate t = load_template(template_path);
  for (const auto& [region, per] : to.region_weights)
    if (t.region_id(region) < 0) {
      std::string known;
      for (const auto& r : t.regions()) known += (known.empty() ? "" : ", ") + r;
      throw UsageError("furrow transfer: --region-weight names region '" + region +
                       "'; template '" + t.name + "' has " + known);
    }
  const mesh::Mesh neutral = mesh::read_mesh(neutral_path), target = mesh::read_mesh(target_path);
  const mesh::Correspondence neutral_c =
      neutral_src.load(neutral, t, neutral_path, "transfer (neutral)");
  const mesh::Correspondence target_c =
      target_src.load(target, t, target_path, "transfer (target)");
  std::vector<pipeline::DetailMaps> maps;
  std::vector<mesh::Mesh> meshes;
  std::vector<std::string> paths;
  for (const auto& n : names) {
    maps.push_back(pipeline::read_detail_maps(details[n]));
    paths.push_back(details[n]);
    meshes.push_back(mesh::read_mesh(expressions[n]));
  }
  to.numerics = dev.numerics();
  to.schedule = dev.schedule;
  std::printf("furrow transfer: %zu expression(s) onto %s, %s form, on %s\n", names.size(),
              target_path.c_str(),
              maps[0].attributes.count("furrow.cancel")
                  ? maps[0].attributes.at("furrow.cancel").c_str()
                  : "frame",
              dev.runtime().info().name.c_str());
  const auto setup = pipeline::prepare_transfer(names, std::move(maps), paths, t, neutral,
                                                neutral_c, std::move(meshes), target, target_c);
  const auto r = pipeline::transfer_frame(ops::Target(dev.executor()), setup, weights, to);

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (!std::filesystem::is_directory(out_dir))
    throw OutputError("furrow transfer: cannot create the folder '" + out_dir + "'");
  const auto file = [&](const char* name) {
    return (std::filesystem::path(out_dir) / name).string();
  };
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  std::string wtext;
  for (std::size_t i = 0; i < names.size(); ++i)
    wtext += (i ? "," : "") + names[i] + "=" + std::to_string(weights[i]);
  w.attributes = {{"furrow.version", FURROW_VERSION},
                  {"furrow.command", "transfer"},
                  {"furrow.target", target_path},
                  {"furrow.weights", wtext},
                  {"furrow.template", t.name},
                  {"furrow.space", "object space (the target's, undeformed frame)"}};
  map::write_exr(file("normal_atlas.exr"), r.normal_atlas, w);
  map::write_exr(file("large_scale_atlas.exr"), r.large_scale_atlas, w);
  if (!r.normal_own.empty()) {
    map::write_exr(file("normal.exr"), r.normal_own, w);
    map::write_png(file("normal.png"), r.normal_own, 8, map::Encoding::normal);
  }
  mesh::Mesh deformed = target;
  deformed.positions = r.deformed;
  deformed.normals.clear();
  deformed.triangle_normals.clear();
  mesh::write_obj(file("mesh.obj"), deformed, "furrow transfer: " + target_path + " with " + wtext);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "wrote %s/{normal_atlas,large_scale_atlas%s}.exr and mesh.obj in %.1f s (large scale %s)\n",
      out_dir.c_str(), r.normal_own.empty() ? "" : ",normal", seconds,
      setup.shared_topology ? "by the shared topology" : "through the atlas");
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
