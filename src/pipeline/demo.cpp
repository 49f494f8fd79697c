#include "furrow/pipeline/demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/engine_pack.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/synth.hpp"
#include "furrow/pipeline/viewer.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The generated faces (pipeline/synth.hpp) and their truths: the example person (a scan:
// meshes of one topology with detailed normal maps), the target person (a clean neutral mesh
// of another topology; its true expression normals are what the method should produce).
struct DemoFaces {
  synth::Person example = synth::example_person(), target = synth::target_person();
  std::vector<synth::Expression> expressions = synth::expressions();
  std::vector<std::string> names;
  synth::Face e0, f0;
  std::vector<synth::Face> ei;
  // The dense example set: the same person scanned, its meshes carrying the wrinkles, pores
  // and aging lines in their geometry (synth::make_face's `displaced`), its normal maps the same.
  synth::Face dense_e0;
  std::vector<synth::Face> dense_ei;
  map::Map e0_normals, leak_region;
  std::vector<map::Map> ei_normals, truth, wrinkles, area;  // per expression
};

DemoFaces make_faces(const mesh::FaceTemplate& t, int size) {
  DemoFaces f;
  for (auto e : f.expressions) f.names.push_back(synth::to_string(e));
  f.e0 = synth::make_face(f.example, synth::Expression::neutral, t);
  for (auto e : f.expressions) f.ei.push_back(synth::make_face(f.example, e, t));
  f.dense_e0 = synth::make_face(f.example, synth::Expression::neutral, t, true);
  for (auto e : f.expressions) f.dense_ei.push_back(synth::make_face(f.example, e, t, true));
  f.f0 = synth::make_face(f.target, synth::Expression::neutral, t);
  f.e0_normals = synth::true_normals(f.example, synth::Expression::neutral, size, true);
  for (auto e : f.expressions) {
    f.ei_normals.push_back(synth::true_normals(f.example, e, size, true));
    f.truth.push_back(synth::true_normals(f.target, e, size, false));
    f.wrinkles.push_back(synth::wrinkle_region(f.target, e, size));
    f.area.push_back(synth::texel_area(f.target, e, size));
  }
  f.leak_region = synth::aging_region(f.example, size);
  return f;
}

// The faces as files in faces/, for a user to run the commands on.
template <class File>
void write_faces(const DemoFaces& f, const mesh::FaceTemplate& t, const File& file) {
  map::ExrWriteOptions half;
  half.precision = map::Precision::f16;
  mesh::write_obj(file("faces/example_neutral.obj"), f.e0.mesh, "furrow demo: the example person");
  mesh::write_obj(file("faces/dense_example_neutral.obj"), f.dense_e0.mesh,
                  "furrow demo: the example person, dense (a scan's geometry)");
  mesh::write_landmarks(file("faces/dense_example_neutral.landmarks.json"), f.dense_e0.landmarks,
                        t);
  mesh::write_obj(file("faces/target_neutral.obj"), f.f0.mesh, "furrow demo: the target person");
  mesh::write_landmarks(file("faces/example_neutral.landmarks.json"), f.e0.landmarks, t);
  mesh::write_landmarks(file("faces/target_neutral.landmarks.json"), f.f0.landmarks, t);
  map::write_exr(file("faces/example_neutral.normal.exr"), f.e0_normals, half);
  for (std::size_t i = 0; i < f.names.size(); ++i) {
    mesh::write_obj(file("faces/example_" + f.names[i] + ".obj"), f.ei[i].mesh, "furrow demo");
    mesh::write_obj(file("faces/dense_example_" + f.names[i] + ".obj"), f.dense_ei[i].mesh,
                    "furrow demo, dense");
    map::write_exr(file("faces/example_" + f.names[i] + ".normal.exr"), f.ei_normals[i], half);
    map::write_exr(file("faces/target_" + f.names[i] + ".truth.exr"), f.truth[i], half);
  }
}

// How far furrow's atlas places each vertex from where the generator laid it out (the
// template's coordinates), in mm: the registration the transfer can hope for. {mean, max}.
std::pair<double, double> registration_mm(const mesh::Correspondence& c, const synth::Person& p) {
  double sum = 0, worst = 0;
  std::size_t n = 0;
  const auto cm = synth::cm_per_atlas_unit(p);
  for (std::size_t v = 0; v < c.mesh.positions.size(); ++v) {
    const auto iv = c.input_vertex[v];
    if (iv < 0 || !c.in_atlas[v]) continue;
    const auto uv = synth::atlas_uv_of_vertex(p, std::size_t(iv));
    const double du = (c.atlas_uv[v][0] - uv[0]) * cm[0], dv = (c.atlas_uv[v][1] - uv[1]) * cm[1];
    const double e = 10 * std::sqrt(du * du + dv * dv);
    sum += e, ++n, worst = std::max(worst, e);
  }
  return {n ? sum / double(n) : 0.0, worst};
}

}  // namespace

DemoResult run_demo(const ops::Target& target, const DemoOptions& o, const Log& log,
                    const RenderCallbacks& animation) {
  // Messages as printf formats, each a line for `log`.
  const auto say = [&log](const char* format, ...) {
    if (!log) return;
    char buf[4096];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buf, sizeof buf, format, args);
    va_end(args);
    std::string text = buf;
    while (!text.empty() && text.back() == '\n') text.pop_back();
    log(text);
  };
  const int size = o.size;
  const std::string& out_dir = o.out_dir;
  const std::vector<int>& frames = o.frames;
  if (size < 128 || size > 8192)
    throw UsageError("pipeline::run_demo(): size " + std::to_string(size) + ", expected 128..8192");
  const auto start = std::chrono::steady_clock::now();
  map::make_output_folder((fs::path(out_dir) / "faces").string(), "pipeline::run_demo()");
  const auto file = [&](const std::string& name) { return (fs::path(out_dir) / name).string(); };
  const mesh::FaceTemplate& t = mesh::default_face_template();
  say("ground-truth faces, maps %d x %d, on %s\n", size, size, o.device_name.c_str());

  // 1. The faces (DemoFaces).
  auto t0 = std::chrono::steady_clock::now();
  const DemoFaces faces = make_faces(t, size);
  write_faces(faces, t, file);
  const synth::Person &ex = faces.example, &tg = faces.target;
  const std::vector<synth::Expression>& exprs = faces.expressions;
  const std::vector<std::string>& names = faces.names;
  const synth::Face &e0 = faces.e0, &f0 = faces.f0;
  const std::vector<synth::Face>& ei = faces.ei;
  const map::Map& e0_normals = faces.e0_normals;
  const std::vector<map::Map>&ei_normals = faces.ei_normals, &truth = faces.truth,
        &wrinkles = faces.wrinkles, &area = faces.area;
  const map::Map& leak_region = faces.leak_region;
  map::ExrWriteOptions half;
  half.precision = map::Precision::f16;
  say("faces (%zu and %zu vertices) in %.1f s -> %s/faces\n", e0.mesh.positions.size(),
      f0.mesh.positions.size(), since(t0), out_dir.c_str());

  // 2. Both neutrals into the atlas; the examples' maps there; details, cancelled and not.
  t0 = std::chrono::steady_clock::now();
  // The two are independent: one on each core.
  auto target_c = std::async(std::launch::async,
                             [&] { return synth::correspond(f0, t, "the target neutral"); });
  const auto e0_c = synth::correspond(e0, t, "the example neutral");
  const auto f0_c = target_c.get();
  say("correspondences in %.1f s (flipped: %zu and %zu)\n", since(t0), e0_c.report.flipped,
      f0_c.report.flipped);
  for (const auto* pc : {&e0_c, &f0_c}) {
    const synth::Person& pp = pc == &e0_c ? ex : tg;
    const auto [mean, worst] = registration_mm(*pc, pp);
    say("%s registration: mean %.2f mm, max %.2f mm\n", pp.name.c_str(), mean, worst);
  }
  t0 = std::chrono::steady_clock::now();
  mesh::BakeOptions bo;
  bo.size = size;
  bo.feather = 0.5;  // 5 mm
  bo.normal_map = &e0_normals;
  ExtractOptions frame_form, object_form;
  object_form.form = ops::CancelForm::object;
  for (auto* form : {&frame_form, &object_form}) {
    form->numerics = o.numerics;
    form->schedule = o.schedule;
  }
  const std::vector<float> sigmas = default_sigmas(size);
  struct Variant {
    std::string name, what;
    std::vector<float> sigmas;
    const ExtractOptions* options;
    bool raw = false;
  };
  // The sigma variants pick the default: half of it ({2, 8, 32} at 4K, furrow's first default)
  // and twice it frame the chosen one (the defaults of a map half or twice as large, so that
  // the small-map floor of half a texel holds for them too).
  const std::vector<float> finer = default_sigmas(size / 2), coarser = default_sigmas(2 * size);
  const std::vector<Variant> variants{
      {"furrow", "furrow (frame form, default sigmas)", sigmas, &frame_form},
      {"object form", "furrow, object-space cancelling", sigmas, &object_form},
      {"sigmas /2", "furrow, frame form, half the sigmas", finer, &frame_form},
      {"sigmas x2", "furrow, frame form, twice the sigmas", coarser, &frame_form},
      {"raw details", "details not cancelled (the paper's Figure 4, middle)", sigmas, &frame_form,
       true}};
  std::vector<mesh::Mesh> expression_meshes;
  std::vector<const map::Map*> expression_normals;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    expression_meshes.push_back(ei[i].mesh);
    expression_normals.push_back(&ei_normals[i]);
  }
  // Each expression baked once, for every variant; the large scale split off as the default
  // path does (docs/method.md 4.1: these meshes are coarse, so it leaves them as they are).
  auto baked = bake_examples(t, e0_c, names, expression_meshes, bo, expression_normals);
  const LargeScaleOptions split_options;
  say("the coarse example set:");
  const ExampleLargeScale large =
      split_examples(e0.mesh, e0_c, names, expression_meshes, coarsest_sigma(baked, frame_form),
                     split_options, log);
  bake_large_scale(baked, large, t, e0_c, bo);
  std::vector<std::vector<DetailMaps>> details(variants.size());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    auto o = *variants[v].options;
    o.sigmas = variants[v].sigmas;
    // As logs, what the transfer consumes, once for every frame below.
    details[v] = as_logs(extract_details(
        target, baked, t, o, variants[v].raw ? DetailKind::raw : DetailKind::cancelled));
    if (v == 0)
      for (std::size_t i = 0; i < exprs.size(); ++i)
        write_detail_maps(file("detail_" + names[i] + ".exr"), details[v][i], o);
  }
  say("baked and extracted %zu expressions x %zu variants in %.1f s\n", exprs.size(),
      variants.size(), since(t0));

  // 3. The expressions' shapes onto the target (another topology: through the atlas).
  t0 = std::chrono::steady_clock::now();
  TransferSources sources{&t, &large.neutral, &e0_c, {}, &f0.mesh, &f0_c};
  for (std::size_t i = 0; i < exprs.size(); ++i)
    sources.expressions.push_back({names[i], details[0][i], names[i], large.expressions[i]});
  TransferSetup setup = prepare_transfer(std::move(sources));
  say("deformation transfer of %zu shapes in %.1f s\n", exprs.size(), since(t0));

  // 4. Every variant per expression at weight 1, against the truth.
  t0 = std::chrono::steady_clock::now();
  TransferOptions to;
  to.numerics = o.numerics;
  to.schedule = o.schedule;
  to.feather = 0.5;
  to.own_size = size;
  std::vector<EvaluationRow> rows;
  std::vector<EvaluationMasks> masks_of(exprs.size());     // per expression, for the dense set too
  std::vector<std::vector<map::Map>> shown(exprs.size());  // per expression: pictures
  std::vector<std::vector<std::string>> labels(exprs.size());
  const float error_top = 10.0f;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    std::vector<float> w(exprs.size(), 0.0f);
    w[i] = 1.0f;
    EvaluationMasks masks;
    const auto measure_one = [&](const std::string& method, const map::Map& out) {
      rows.push_back(measure(names[i], method, out, truth[i], area[i], masks));
      rows.back().examples = "coarse";
    };
    shown[i].push_back(shade_normals(truth[i]));
    labels[i].push_back(names[i] + "\ntruth");
    for (std::size_t v = 0; v < variants.size(); ++v) {
      setup.details = details[v];
      setup.form = variants[v].options->form;
      const auto r = transfer_frame(target, setup, w, to);
      if (v == 0) {
        // The face: where the atlas reaches in the target's own UVs.
        const map::Map support = mesh::resample_to_own_uvs(setup.target_atlas, r.large_scale_atlas,
                                                           size, 0, "the target");
        masks = evaluation_masks(support, wrinkles[i], leak_region);
        masks_of[i] = masks;
        measure_one("large scale only", r.large_scale_own);
        shown[i].push_back(shade_normals(r.large_scale_own));
        labels[i].push_back("large scale\nonly");
        shown[i].push_back(value_heat(angle_map(r.large_scale_own, truth[i]), error_top));
        labels[i].push_back("its error");
        map::write_exr(file("target_" + names[i] + ".furrow.exr"), r.normal_own, half);
      }
      measure_one(variants[v].name, r.normal_own);
      if (v == 0 || variants[v].raw) {
        shown[i].push_back(shade_normals(r.normal_own));
        labels[i].push_back(variants[v].raw ? "raw details\n(not cancelled)" : "furrow");
        shown[i].push_back(value_heat(angle_map(r.normal_own, truth[i]), error_top));
        labels[i].push_back("its error");
      }
    }
    say("%s measured (%zu variants) at %.1f s\n", names[i].c_str(), variants.size() + 1, since(t0));
  }
  setup.details = details[0];
  setup.form = ops::CancelForm::frame;

  // 4b. The dense example set (a scan's meshes): its large scale split off by default, against
  // the same path without the split and the raw details.
  {
    t0 = std::chrono::steady_clock::now();
    const auto d0_c = synth::correspond(faces.dense_e0, t, "the dense example neutral");
    std::vector<mesh::Mesh> dense_meshes;
    for (const auto& f : faces.dense_ei) dense_meshes.push_back(f.mesh);
    auto dense_baked = bake_examples(t, d0_c, names, dense_meshes, bo, expression_normals);
    say("the dense example set:");
    const ExampleLargeScale dense_large =
        split_examples(faces.dense_e0.mesh, d0_c, names, dense_meshes,
                       coarsest_sigma(dense_baked, frame_form), split_options, log);
    if (!dense_large.record.split())
      throw InternalError(
          "pipeline::run_demo(): the dense examples were not split; the bound on the normal "
          "change is above what a scan's wrinkles turn");
    // Without the split: furrow 0.1's path (the neutral's details not following the stretch).
    ExtractOptions before_split = frame_form;
    before_split.follow_stretch = false;
    const auto unsplit_details = extract_details(target, dense_baked, t, before_split);
    bake_large_scale(dense_baked, dense_large, t, d0_c, bo);
    const auto dense_details = as_logs(extract_details(target, dense_baked, t, frame_form));
    const auto dense_raw_split =
        as_logs(extract_details(target, dense_baked, t, frame_form, DetailKind::raw));
    const auto setup_of = [&](const mesh::Mesh& n, const std::vector<mesh::Mesh>& shapes,
                              const std::vector<DetailMaps>& d) {
      TransferSources src{&t, &n, &d0_c, {}, &f0.mesh, &f0_c};
      for (std::size_t i = 0; i < exprs.size(); ++i)
        src.expressions.push_back({names[i], d[i], names[i] + " (dense)", shapes[i]});
      return prepare_transfer(std::move(src));
    };
    TransferSetup split_setup =
        setup_of(dense_large.neutral, dense_large.expressions, dense_details);
    TransferSetup unsplit_setup = setup_of(faces.dense_e0.mesh, dense_meshes, unsplit_details);
    say("dense examples: corresponded, baked, split, extracted and transferred in %.1f s\n",
        since(t0));
    for (std::size_t i = 0; i < exprs.size(); ++i) {
      std::vector<float> w(exprs.size(), 0.0f);
      w[i] = 1.0f;
      const auto measure_dense = [&](const std::string& method, const map::Map& out) {
        rows.push_back(measure(names[i], method, out, truth[i], area[i], masks_of[i]));
        rows.back().examples = "dense";
      };
      split_setup.details = dense_details;
      const auto r = transfer_frame(target, split_setup, w, to);
      measure_dense("large scale only", r.large_scale_own);
      measure_dense("furrow", r.normal_own);
      split_setup.details = dense_raw_split;
      measure_dense("raw details", transfer_frame(target, split_setup, w, to).normal_own);
      const auto u = transfer_frame(target, unsplit_setup, w, to);
      measure_dense("unsplit large scale", u.large_scale_own);
      measure_dense("without the split", u.normal_own);
      shown[i].push_back(shade_normals(r.normal_own));
      labels[i].push_back("dense examples:\nfurrow");
      shown[i].push_back(value_heat(angle_map(r.normal_own, truth[i]), error_top));
      labels[i].push_back("its error");
      shown[i].push_back(value_heat(angle_map(u.normal_own, truth[i]), error_top));
      labels[i].push_back("without the split:\nits error");
    }
    say("dense examples measured at %.1f s\n", since(t0));
  }

  // 5. The table, the pictures, a short animation, the report.
  std::vector<std::vector<SheetCell>> sheet;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    std::vector<SheetCell> cells;
    for (std::size_t k = 0; k < shown[i].size(); ++k) cells.push_back({&shown[i][k], labels[i][k]});
    sheet.push_back(std::move(cells));
  }
  const map::Map legend = heat_legend(256, 24);
  sheet.push_back({{&legend, "error 0 to 10 deg"}});
  map::write_png(file("comparison.png"),
                 contact_sheet(sheet, 256, "furrow demo: the target person"), 8,
                 map::Encoding::value);
  double anim_seconds = 0;
  if (!frames.empty()) {
    RenderOptions ro;
    ro.transfer = to;
    ro.output.previews = true;
    ro.out_dir = file("frames");
    ro.attributes = {{"furrow.command", "demo"}, {"furrow.target", "target_neutral.obj"}};
    LoadedSequence source;
    auto& s = source.sequence;
    s.names = names;
    s.source = "furrow demo keys";
    const std::size_t n = frames.size();
    for (std::size_t f = 0; f < n; ++f) {
      const double x = double(f) / double(std::max<std::size_t>(1, n - 1)) * 3.0;  // each in turn
      std::vector<float> w(names.size(), 0.0f);
      for (std::size_t k = 0; k < names.size(); ++k)
        w[k] = float(std::max(0.0, 1.0 - std::abs(x - double(k) - 0.5) * 1.6));
      s.frames.push_back(frames[f]);
      s.weights.push_back(w);
    }
    anim_seconds = render_sequence(target, setup, source, ro, animation).seconds;
    // The engine pack of the target person, its glTF and the viewer of the animation beside
    // the report (furrow view furrow-demo): every frame of it measured and shown.
    const EnginePackOptions po;
    const EnginePack pack = make_engine_pack(target, setup, to, po);
    std::map<int, map::Map> exact;
    const PackEvaluation ev =
        evaluate_engine_pack(target, setup, to, pack, po, s, s.frames, {},
                             [&](int frame, map::Map&& m) { exact[frame] = std::move(m); });
    write_engine_pack(file("export"), pack, setup, s, ev, PackFormat::png16, "target_neutral");
    std::string no_viewer;
    write_viewer(file("export"), pack, s, exact, "target_neutral", no_viewer);
    say("export: %zu expressions in %zu wrinkle maps, the real-time blend %.2f deg from the "
        "exact frames on their wrinkles (mean); %s",
        pack.expressions.size(), pack.wrinkle_maps.size(), ev.wrinkles.mean_degrees,
        no_viewer.empty() ? ("the viewer: furrow view " + file("export")).c_str()
                          : ("warning: " + no_viewer).c_str());
  }

  std::ostringstream md;
  md << "# furrow demo\n\nGround-truth faces (`furrow synth`): an example person (neutral and "
        "brows up, frown, smile; meshes of "
     << e0.mesh.positions.size() << " vertices with detailed normal maps) and a target person ("
     << f0.mesh.positions.size()
     << " vertices, another topology and shape, its own details not given). Two example sets: "
        "coarse (tracked meshes, the large scale only) and dense (the same person's meshes "
        "carrying the wrinkles, aging lines and pores in their geometry, as a scan does; same "
        "normal maps). Maps "
     << size << " x " << size
     << ". The error is the angle between the output and the true normals, area-weighted, in "
        "degrees.\n\n"
     << "- face: where the atlas reaches on the target;\n- wrinkles: the expression's wrinkle "
        "region;\n"
     << "- leak: where the example person's own aging lines are (an uncancelled transfer puts them "
        "on the target).\n\n"
     << results_markdown(rows, true);
  md << "\nMethods: large scale only = deformation transfer, no details (the paper's Figure 4, "
        "left); ";
  for (const auto& v : variants) md << v.name << " = " << v.what << "; ";
  md << "without the split = the dense meshes transferred as they are and the coarsest detail "
        "the blur (docs/method.md 4.1); unsplit large scale = the dense meshes transferred, no "
        "details.";
  md << "\n\n![comparison](comparison.png)\n\nPer expression: the truth, the large scale only and "
        "its error, "
        "furrow and its error, the raw details and their error (0 to 10 degrees).\n";
  if (!frames.empty())
    md << "\nA " << frames.size()
       << "-frame animation is in `frames/` (normal maps, tangent-space maps, meshes, previews).\n";
  {
    map::AtomicFile report(file("report.md"));
    std::ofstream(report.temp_path()) << md.str();
    report.commit();
  }
  // The same as JSON lines, for scripts and tracking.
  write_results_jsonl(file("results.jsonl"), rows);
  say("done in %.1f s (animation %.1f s); the report is %s\n\n%s", since(start), anim_seconds,
      file("report.md").c_str(), results_text(rows, true).c_str());
  DemoResult result;
  result.rows = std::move(rows);
  result.report = file("report.md");
  result.animation_seconds = anim_seconds;
  return result;
}

}  // namespace furrow::pipeline
