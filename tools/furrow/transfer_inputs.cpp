#include "transfer_inputs.hpp"

#include <algorithm>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "named_args.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void TransferInputs::add_options(po::options_description& o) {
  neutral_atlas.role = "neutral-";
  target_atlas.role = "target-";
  o.add_options()  //
      ("details,D", po::value(&m_detail_args)->composing(),
       "NAME=FILE: an expression's detail maps (furrow extract)")                    //
      ("neutral", po::value(&neutral)->required(), "the examples' neutral mesh E0")  //
      ("expression,e", po::value(&m_expression_args)->composing(),
       "NAME=FILE: the expression's mesh Ei (E0's topology)")  //
      ("coarse-neutral", po::value(&coarse_neutral),
       "E0's coarse mesh (a capture's tracked mesh), when the details were extracted against "
       "coarse meshes")  //
      ("coarse-expression", po::value(&m_coarse_args)->composing(),
       "NAME=FILE: Ei's coarse mesh, with --coarse-neutral")                            //
      ("neutral-landmarks", po::value(&neutral_atlas.landmarks), "E0's landmark file")  //
      ("neutral-correspondence", po::value(&neutral_atlas.correspondence),
       "E0's correspondence (furrow correspond)")                                               //
      ("target,t", po::value(&target)->required(), "the target face F, neutral")                //
      ("target-landmarks", po::value(&target_atlas.landmarks), "F's landmark file")             //
      ("target-correspondence", po::value(&target_atlas.correspondence), "F's correspondence")  //
      ("neutral-atlas-uvs", po::bool_switch(&neutral_atlas.atlas_uvs),
       "E0's own UVs are the atlas (a shared UV layout, or furrow correspond's OBJ)")  //
      ("target-atlas-uvs", po::bool_switch(&target_atlas.atlas_uvs),
       "F's own UVs are the atlas (a shared UV layout, or furrow correspond's OBJ)")  //
      ("gain", po::value(&gains), "per-scale gain, finest first, e.g. 1,1.5,1")       //
      ("blend", po::value(&blend)->default_value(blend, shown(blend)),
       "log (additive) or nlerp (the paper's)")  //
      ("own-size", po::value(&options.own_size)->default_value(0, shown(0)),
       "size of the target's own-UV maps (0: the details')")  //
      ("feather-mm", po::value(&feather_mm)->default_value(feather_mm, shown(feather_mm)),
       "transfer weight feathering (mm)")  //
      ("unit-mm", po::value(&unit_mm)->default_value(unit_mm, shown(unit_mm)),
       "millimetres per mesh unit")  //
      ("sparse-bound", po::value(&sparse_bound)->default_value(sparse_bound, shown(sparse_bound)),
       "hold the details by tiles, leaving out tiles whose detail stays within this angle, "
       "degrees (0: the frames of dense details)")  //
      ("green", po::value(&green)->default_value(green, shown(green)),
       "tangent-space green axis: y+ (OpenGL, Blender, glTF) or y- (DirectX, Unreal)")  //
      ("tangents", po::value(&tangents)->default_value(tangents, shown(tangents)),
       "the tangent-space maps' MikkTSpace frames: frame (each frame's deformed mesh, for "
       "renderers that recompute tangents) or bind-pose (the undeformed target's, for engines "
       "that keep them)")  //
      ("compression", po::value(&compression)->default_value(compression, shown(compression)),
       "the maps' EXR codec: zip, zips, rle (a third of zip's encoding time, 1.4x its bytes), "
       "piz, pxr24 or none (the lossless ones on half)")  //
      ("zip-level", po::value(&zip_level),
       "zlib's level for zip and zips, 1 (fastest: a quarter to a third less encoding time for "
       "about 14 % more bytes) to 9 (smallest); default OpenEXR's, 4")  //
      ("udim-tiles", po::value(&udim_tiles)->default_value(udim_tiles, shown(udim_tiles)),
       "a target over several UDIM tiles: the tiles whose own-UV maps are written, e.g. 1001 "
       "or 1001,1002; all: every tile")  //
      ("no-tangent-space", po::bool_switch(&no_tangent_space),
       "skip the tangent-space normal maps")                                             //
      ("previews", po::bool_switch(&output.previews), "also write shaded PNG previews")  //
      ("through-atlas", po::bool_switch(&through_atlas),
       "large-scale transfer through the atlas even where the target shares the examples' "
       "topology")  //
      ("template", po::value(&template_path), "face template JSON (default: the built-in face68)");
}

std::vector<std::string> TransferInputs::names() const {
  std::vector<std::string> out;
  for (const auto& [n, f] : details) out.push_back(n);
  return out;
}

void TransferInputs::finish_parsing() {
  for (const auto& d : m_detail_args) {
    const auto [n, f] = parse_named(d, "--details");
    for (const auto& [m, g] : details)
      if (m == n) throw UsageError("--details names '" + n + "' twice");
    details.emplace_back(n, f);
  }
  for (const auto& e : m_expression_args) {
    const auto [n, f] = parse_named(e, "--expression");
    expressions[n] = f;
  }
  for (const auto& e : m_coarse_args) {
    const auto [n, f] = parse_named(e, "--coarse-expression");
    coarse_expressions[n] = f;
  }
  if (details.empty()) throw UsageError("give the expressions' detail maps with -D NAME=FILE");
  const auto known = names();
  for (const auto& [n, f] : expressions)
    if (std::find(known.begin(), known.end(), n) == known.end())
      throw UsageError("--expression '" + n + "' has no detail maps (-D " + n + "=FILE)");
  for (const auto& n : known)
    if (!expressions.count(n))
      throw UsageError("expression '" + n + "' has no mesh (-e " + n + "=FILE)");
  if (coarse_neutral.empty() && !coarse_expressions.empty())
    throw UsageError("--coarse-expression needs --coarse-neutral");
  for (const auto& [n, f] : coarse_expressions)
    if (std::find(known.begin(), known.end(), n) == known.end())
      throw UsageError("--coarse-expression '" + n + "' has no detail maps (-D " + n + "=FILE)");
  if (!coarse_neutral.empty())
    for (const auto& n : known)
      if (!coarse_expressions.count(n))
        throw UsageError("expression '" + n + "' has no coarse mesh (--coarse-expression " + n +
                         "=FILE), which --coarse-neutral needs");
  if (!gains.empty()) options.gains = parse_numbers<float>(gains, "--gain");
  options.mode = ops::parse_blend_mode(blend);
  if (!(unit_mm > 0)) throw UsageError("--unit-mm " + number_text(unit_mm) + ": expected > 0");
  if (!(feather_mm >= 0))
    throw UsageError("--feather-mm " + number_text(feather_mm) + ": expected 0 or more");
  if (!(sparse_bound >= 0 && sparse_bound <= 1))
    throw UsageError("--sparse-bound " + shown(sparse_bound) + ": expected 0 to 1 degree");
  if (options.own_size != 0 && (options.own_size < 16 || options.own_size > 16384))
    throw UsageError("--own-size " + std::to_string(options.own_size) +
                     ": expected 0 (the details' size) or 16..16384, as a job's transfer.own_size");
  options.feather = feather_mm / unit_mm;
  output.green = option_value("--green", [&] { return mesh::parse_green_axis(green); });
  output.tangents =
      option_value("--tangents", [&] { return pipeline::parse_tangent_basis(tangents); });
  output.tangent_space = !no_tangent_space;
  output.compression =
      option_value("--compression", [&] { return pipeline::frame_compression(compression); });
  if (zip_level != -1)
    option_value("--zip-level", [&] {
      if (zip_level < 1)
        throw InputError("zip level " + std::to_string(zip_level) +
                         ", expected 1 (fastest) to 9 (smallest)");
      output.zip_level = zip_level;
      pipeline::check_frame_zip_level(output.zip_level, output.compression);
    });
  options.udim_tiles =
      option_value("--udim-tiles", [&] { return mesh::parse_udim_tiles(udim_tiles); });
}

pipeline::Job TransferInputs::job(const std::string& out_dir) const {
  pipeline::Job j;
  j.template_path = template_path;
  j.unit_mm = unit_mm;
  j.neutral = neutral;
  j.neutral_placement = neutral_atlas.placement();
  j.coarse_neutral = coarse_neutral;
  for (const auto& [n, file] : details)
    j.expressions.push_back({n, expressions.at(n), file,
                             coarse_neutral.empty() ? std::string() : coarse_expressions.at(n)});
  j.target = target;
  j.target_placement = target_atlas.placement();
  j.transfer = options;
  j.through_atlas = through_atlas;
  j.transfer_sparse_bound = sparse_bound;
  j.output_folder = out_dir;
  j.frames_subfolder = "";
  j.keep_intermediates = false;
  j.output = output;
  j.sheet = names();
  return j;
}

void parse_region_weights(const std::vector<std::string>& args,
                          const std::vector<std::string>& names,
                          std::map<std::string, std::map<std::string, float>>& out) {
  for (const auto& rw : args) {
    const auto colon = rw.find(':');
    if (colon == std::string::npos || colon == 0)
      throw UsageError("--region-weight \"" + rw + "\" is not REGION:NAME=W");
    const std::string region = rw.substr(0, colon);
    const auto [n, value] = parse_named(rw.substr(colon + 1), "--region-weight " + region);
    if (std::find(names.begin(), names.end(), n) == names.end())
      throw UsageError("--region-weight names '" + n +
                       "', which is not among the expressions given (-D)");
    const auto v = parse_numbers<float>(value, "--region-weight " + region + ":" + n);
    if (v.size() != 1) throw UsageError("--region-weight " + rw + " is not one number");
    if (!pipeline::is_valid_weight(v[0]))
      throw UsageError("--region-weight " + rw + ": " + pipeline::kWeightExpected);
    if (out[region].count(n))
      throw UsageError("--region-weight names '" + n + "' in region '" + region +
                       "' twice; give each once");
    out[region][n] = v[0];
  }
}

void check_regions(const std::map<std::string, std::map<std::string, float>>& region_weights,
                   const mesh::FaceTemplate& t) {
  for (const auto& [region, per] : region_weights)
    if (t.regions_named(region).empty())
      throw UsageError("--region-weight names region '" + region + "'; template '" + t.name +
                       "' has " + mesh::region_list(t));
}

}  // namespace furrow::tools
