#include "furrow/pipeline/sculpt_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/smooth.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;

SculptSet find_sculpts(const std::string& folder, const std::string& rest_file) {
  const fs::path rest = fs::path(folder) / rest_file;
  if (!fs::is_regular_file(rest))
    throw InputError("pipeline::find_sculpts(): '" + rest.string() + "' is not there; expected " +
                     "the rest mesh of a sculpt set");
  const std::string stem = fs::path(rest_file).stem().string();
  const std::string prefix =
      stem.substr(0, stem.find('_') == std::string::npos ? 0 : stem.find('_') + 1);
  SculptSet s;
  s.rest = rest.string();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (!e.is_regular_file()) continue;
    const fs::path p = e.path();
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".glb") continue;
    const std::string name = p.stem().string();
    if (p.filename() == fs::path(rest_file).filename() || name.rfind(prefix, 0) != 0 ||
        name.size() == prefix.size())
      continue;
    s.expressions.push_back({name.substr(prefix.size()), p.string()});
  }
  std::sort(s.expressions.begin(), s.expressions.end());
  if (s.expressions.empty())
    throw InputError("pipeline::find_sculpts(): '" + folder + "' has no expressions beside " +
                     rest_file + " (expected " + prefix + "NAME.obj files)");
  return s;
}

SculptEvaluation evaluate_sculpts(const ops::Target& target, const SculptSet& sculpts,
                                  const SculptEvaluationOptions& o, const Log& log) {
  const auto start = std::chrono::steady_clock::now();
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const int size = o.size;
  map::make_output_folder(o.out_dir, "pipeline::evaluate_sculpts()");
  const auto file = [&](const std::string& n) { return (fs::path(o.out_dir) / n).string(); };
  const mesh::Mesh rest = mesh::read_mesh(sculpts.rest);
  std::vector<std::string> names;
  std::vector<mesh::Mesh> sculpt;
  for (const auto& [n, path] : sculpts.expressions) {
    names.push_back(n);
    sculpt.push_back(mesh::read_mesh(path));
  }
  FacePlacement placement;
  placement.landmarks = o.landmarks;
  const mesh::Correspondence rest_c = place_in_atlas(rest, sculpts.rest, t, placement);

  // The examples' details (the sculpts in the atlas, cancelled against the rest).
  ExtractOptions eo;
  eo.sigmas = o.sigmas;
  eo.numerics = o.numerics;
  eo.schedule = o.schedule;
  mesh::BakeOptions bo;
  bo.size = size;
  bo.feather = o.feather;
  auto baked = bake_examples(t, rest_c, names, sculpt, bo);
  // The coarse captures' smoothing (fixed, so that the split cannot move the truth): the rest
  // and each sculpt flowed alike. A capture comes with its tracked meshes of the examples, so
  // these are the examples' large scale given beside the detailed ones (docs/method.md 4.1).
  const auto smoothed = [&](const mesh::Mesh& m, const std::string& what) {
    mesh::Mesh out = m;
    out.positions = mesh::smooth_shape(m, o.smooth_time, o.smooth_iterations, what);
    out.normals.clear();
    out.triangle_normals.clear();
    return out;
  };
  const mesh::Mesh rest_coarse = smoothed(rest, "the rest");
  std::vector<mesh::Mesh> sculpt_coarse;
  for (std::size_t i = 0; i < names.size(); ++i)
    sculpt_coarse.push_back(smoothed(sculpt[i], names[i]));
  const ExampleLargeScale large = o.large_scale.mode == LargeScaleMode::off
                                      ? as_given(rest, sculpt)
                                      : given_large_scale(rest, rest_coarse, names, sculpt_coarse);
  std::vector<DetailMaps> unsplit;
  if (large.record.split()) {
    ExtractOptions before_split = eo;  // furrow 0.1's path
    before_split.follow_stretch = false;
    unsplit = as_logs(extract_details(target, baked, t, before_split));
  }
  bake_large_scale(baked, large, t, rest_c, bo);
  // As logs, what the transfer consumes, once for every frame below.
  const auto details = as_logs(extract_details(target, baked, t, eo));
  const auto raw = as_logs(extract_details(target, baked, t, eo, DetailKind::raw));
  TransferSources sources{&t, &large.neutral, &rest_c, {}, &rest, &rest_c};
  for (std::size_t i = 0; i < names.size(); ++i)
    sources.expressions.push_back(
        {names[i], details[i], sculpts.expressions[i].second, large.expressions[i]});
  TransferSetup setup = prepare_transfer(std::move(sources));
  TransferOptions to;
  to.numerics = o.numerics;
  to.schedule = o.schedule;
  to.feather = bo.feather;
  to.own_size = size;

  // Per expression: the coarse capture, the truth (the sculpt's normals in its own UVs), the
  // methods; the wrinkle region is where the sculpt's normals differ from the capture's.
  const auto& rest_smooth = rest_coarse.positions;
  SculptEvaluation result;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& smooth_e = sculpt_coarse[i].positions;
    CaptureFrame capture;
    for (std::size_t v = 0; v < rest.positions.size(); ++v)
      capture.unposed.push_back({rest.positions[v][0] + smooth_e[v][0] - rest_smooth[v][0],
                                 rest.positions[v][1] + smooth_e[v][1] - rest_smooth[v][1],
                                 rest.positions[v][2] + smooth_e[v][2] - rest_smooth[v][2]});
    const auto truth_b = mesh::bake_own_uvs(sculpt[i], t, bo, names[i]);
    const map::Map truth = truth_b.normal_and_support();
    const map::Map& area = truth_b.support;
    std::vector<float> w(names.size(), 0.0f);
    w[i] = 1.0f;
    setup.details = details;
    const auto ours = transfer_frame(target, setup, w, to, &capture);
    setup.details = raw;
    const auto theirs = transfer_frame(target, setup, w, to, &capture);
    setup.details = details;
    const map::Map support =
        mesh::resample_to_own_uvs(setup.target_atlas, ours.large_scale_atlas, size, 0, names[i]);
    const map::Map diff = angle_map(ours.large_scale_own, truth);
    map::Map region(size, size, 1);
    for (std::size_t k = 0; k < region.texel_count(); ++k)
      region.set(k, diff.get(k) > o.wrinkle_degrees && truth_b.support.get(k) > 0.5f ? 1.0f : 0.0f);
    EvaluationMasks masks = evaluation_masks(support, region, map::Map());
    for (std::size_t k = 0; k < masks.face.texel_count(); ++k)
      if (truth_b.support.get(k) <= 0.5f) masks.face.set(k, 0.0f);
    result.rows.push_back(
        measure(names[i], "large scale only", ours.large_scale_own, truth, area, masks));
    result.rows.push_back(measure(names[i], "raw details", theirs.normal_own, truth, area, masks));
    result.rows.push_back(measure(names[i], "furrow", ours.normal_own, truth, area, masks));
    // Where each method is off, 0 to 20 degrees (the wrinkle region's errors reach that).
    const auto error_png = [&](const std::string& name, const map::Map& out) {
      map::write_png(file(names[i] + "." + name + "_error.png"),
                     value_heat(angle_map(out, truth), 20.0f), 8, map::Encoding::value);
    };
    error_png("capture", ours.large_scale_own);
    error_png("furrow", ours.normal_own);
    if (!unsplit.empty()) {
      setup.details = unsplit;
      const auto before = transfer_frame(target, setup, w, to, &capture);
      setup.details = details;
      result.rows.push_back(
          measure(names[i], "without the split", before.normal_own, truth, area, masks));
      error_png("unsplit", before.normal_own);
    }
    map::write_png(file(names[i] + ".furrow.png"), shade_normals(ours.normal_own), 8,
                   map::Encoding::value);
    map::write_png(file(names[i] + ".truth.png"), shade_normals(truth), 8, map::Encoding::value);
    if (log) log(names[i] + " measured");
  }

  std::ostringstream md;
  md << "# furrow on sculpted expressions\n\nThe sculpted expressions of " << sculpts.rest
     << " are the truth; the coarse capture of each is rest + smooth(expression) - smooth(rest) "
        "(mean curvature flow, time "
     << o.smooth_time << ", " << o.smooth_iterations
     << " iterations), and those smoothed meshes are the examples' coarse meshes (their large "
        "scale, docs/method.md 4.1: "
     << large.record.attribute() << "); sigmas";
  for (float s : o.sigmas) md << " " << s;
  md << " texels; maps " << size
     << ". Angle to the sculpt's normals, area-weighted (degrees); the wrinkle region is where "
        "the sculpt differs from its capture by more than "
     << o.wrinkle_degrees << " degrees.\n\n"
     << results_markdown(result.rows, false);
  result.report = file("report.md");
  {
    map::AtomicFile report(result.report);
    std::ofstream(report.temp_path()) << md.str();
    report.commit();
  }
  write_results_jsonl(file("results.jsonl"), result.rows);
  if (log) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "done in %.1f s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    log(std::string(buf) + "; the report is " + result.report + "\n\n" +
        results_text(result.rows, false));
  }
  return result;
}

}  // namespace furrow::pipeline
