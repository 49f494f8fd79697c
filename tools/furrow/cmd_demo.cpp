// furrow demo: the whole method on faces it makes itself (furrow synth's persons), measured
// against their true normals, with a report. The README's main job.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>

#include "command.hpp"
#include "frame_loop.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/metrics.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/synth.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace synth = pipeline::synth;

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

struct Row {
  std::string expression, method;
  pipeline::AngleStats face, wrinkles, leak;
};

}  // namespace

int cmd_demo(const Args& args) {
  po::options_description options("furrow demo");
  std::string out_dir = "furrow-demo";
  int size = default_map_size;
  std::string frame_range = "1-8";
  bool no_animation = false;
  DeviceOptions dev;
  options.add_options()  //
      ("output,o", po::value(&out_dir)->default_value(out_dir, shown(out_dir)),
       "folder for the faces, outputs and report")  //
      ("size", po::value(&size)->default_value(size, shown(size)),
       "map size (atlas and the target's own UVs)")  //
      ("frames", po::value(&frame_range)->default_value(frame_range, shown(frame_range)),
       "frames of the short animation, e.g. 1-8 (each expression in turn across them)")  //
      ("no-animation", po::bool_switch(&no_animation), "skip the short animation");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow demo [-o DIR] [--size N] [--frames RANGE]",
                  "furrow demo -o demo --size 1024"))
    return 0;
  if (size < 128 || size > 8192) throw UsageError("--size must be 128..8192");
  if (frame_range.find_first_not_of("0123456789") == std::string::npos)
    throw UsageError("--frames " + frame_range +
                     ": --frames is a range now, e.g. 1-8, as in furrow animate (was a count); "
                     "--no-animation for none");
  const std::vector<int> frames =
      no_animation ? std::vector<int>{} : pipeline::parse_frame_range(frame_range, "--frames");
  if (frames.size() > 1000)
    throw UsageError("--frames " + frame_range + ": " + std::to_string(frames.size()) +
                     " frames, expected at most 1000");
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(fs::path(out_dir) / "faces");
  if (!fs::is_directory(out_dir)) throw OutputError("cannot create the folder '" + out_dir + "'");
  const auto file = [&](const std::string& name) { return (fs::path(out_dir) / name).string(); };
  dev.open();
  const ops::Target target(dev.executor());
  const mesh::FaceTemplate& t = mesh::default_face_template();
  std::fprintf(stderr, "furrow demo: ground-truth faces, maps %d x %d, on %s\n", size, size,
               dev.runtime().info().name.c_str());

  // 1. The faces: the example person (a scan: meshes of one topology with detailed normal
  // maps), the target person (a clean neutral mesh of another topology; its true expression
  // normals are what the method should produce).
  auto t0 = std::chrono::steady_clock::now();
  const synth::Person ex = synth::example_person(), tg = synth::target_person();
  std::vector<synth::Expression> exprs = synth::expressions();
  std::vector<std::string> names;
  for (auto e : exprs) names.push_back(synth::to_string(e));
  map::ExrWriteOptions half;
  half.precision = map::Precision::f16;
  const synth::Face e0 = synth::make_face(ex, synth::Expression::neutral, t);
  std::vector<synth::Face> ei;
  for (auto e : exprs) ei.push_back(synth::make_face(ex, e, t));
  const synth::Face f0 = synth::make_face(tg, synth::Expression::neutral, t);
  const map::Map e0_normals = synth::true_normals(ex, synth::Expression::neutral, size, true);
  std::vector<map::Map> ei_normals, truth, wrinkles, area;
  for (auto e : exprs) {
    ei_normals.push_back(synth::true_normals(ex, e, size, true));
    truth.push_back(synth::true_normals(tg, e, size, false));
    wrinkles.push_back(synth::wrinkle_region(tg, e, size));
    area.push_back(synth::texel_area(tg, e, size));
  }
  const map::Map leak_region = synth::aging_region(ex, size);
  mesh::write_obj(file("faces/example_neutral.obj"), e0.mesh, "furrow demo: the example person");
  mesh::write_obj(file("faces/target_neutral.obj"), f0.mesh, "furrow demo: the target person");
  mesh::write_landmarks(file("faces/example_neutral.landmarks.json"), e0.landmarks, t);
  mesh::write_landmarks(file("faces/target_neutral.landmarks.json"), f0.landmarks, t);
  map::write_exr(file("faces/example_neutral.normal.exr"), e0_normals, half);
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    mesh::write_obj(file("faces/example_" + names[i] + ".obj"), ei[i].mesh, "furrow demo");
    map::write_exr(file("faces/example_" + names[i] + ".normal.exr"), ei_normals[i], half);
    map::write_exr(file("faces/target_" + names[i] + ".truth.exr"), truth[i], half);
  }
  std::fprintf(stderr, "furrow demo: faces (%zu and %zu vertices) in %.1f s -> %s/faces\n",
               e0.mesh.positions.size(), f0.mesh.positions.size(), since(t0), out_dir.c_str());

  // 2. Both neutrals into the atlas; the examples' maps there; details, cancelled and not.
  t0 = std::chrono::steady_clock::now();
  // The two are independent: one on each core.
  auto target_c = std::async(std::launch::async,
                             [&] { return synth::correspond(f0, t, "the target neutral"); });
  const auto e0_c = synth::correspond(e0, t, "the example neutral");
  const auto f0_c = target_c.get();
  std::fprintf(stderr, "furrow demo: correspondences in %.1f s (flipped: %zu and %zu)\n", since(t0),
               e0_c.report.flipped, f0_c.report.flipped);
  // How far furrow's atlas places each vertex from where the generator laid it out (the
  // template's coordinates), in mm: the registration the transfer can hope for.
  for (const auto* pc : {&e0_c, &f0_c}) {
    const synth::Person& pp = pc == &e0_c ? ex : tg;
    double sum = 0, worst = 0;
    std::size_t n = 0;
    for (std::size_t v = 0; v < pc->mesh.positions.size(); ++v) {
      const auto iv = pc->input_vertex[v];
      if (iv < 0 || !pc->in_atlas[v]) continue;
      const auto uv = synth::atlas_uv_of_vertex(pp, std::size_t(iv));
      const auto cm = synth::cm_per_atlas_unit(pp);
      const double du = (pc->atlas_uv[v][0] - uv[0]) * cm[0],
                   dv = (pc->atlas_uv[v][1] - uv[1]) * cm[1];
      const double e = 10 * std::sqrt(du * du + dv * dv);
      sum += e, ++n, worst = std::max(worst, e);
    }
    std::fprintf(stderr, "furrow demo: %s registration: mean %.2f mm, max %.2f mm\n",
                 pp.name.c_str(), sum / double(n), worst);
  }
  t0 = std::chrono::steady_clock::now();
  mesh::BakeOptions bo;
  bo.size = size;
  bo.feather = 0.5;  // 5 mm
  bo.normal_map = &e0_normals;
  const auto b0 = mesh::bake(e0_c, t, bo, "the example neutral");
  pipeline::ExtractOptions frame_form, object_form;
  object_form.form = ops::CancelForm::object;
  for (auto* o : {&frame_form, &object_form}) {
    o->numerics = dev.numerics();
    o->schedule = dev.schedule();
  }
  const std::vector<float> sigmas = pipeline::default_sigmas(size);
  struct Variant {
    std::string name, what;
    std::vector<float> sigmas;
    const pipeline::ExtractOptions* options;
    bool raw = false;
  };
  // The sigma variants pick the default: half of it ({2, 8, 32} at 4K, furrow's first default)
  // and twice it frame the chosen one (the defaults of a map half or twice as large, so that
  // the small-map floor of half a texel holds for them too).
  const std::vector<float> finer = pipeline::default_sigmas(size / 2),
                           coarser = pipeline::default_sigmas(2 * size);
  const std::vector<Variant> variants{
      {"furrow", "furrow (frame form, default sigmas)", sigmas, &frame_form},
      {"object form", "furrow, object-space cancelling", sigmas, &object_form},
      {"sigmas /2", "furrow, frame form, half the sigmas", finer, &frame_form},
      {"sigmas x2", "furrow, frame form, twice the sigmas", coarser, &frame_form},
      {"raw details", "details not cancelled (the paper's Figure 4, middle)", sigmas, &frame_form,
       true}};
  std::vector<mesh::BakedMaps> baked;  // each expression once, for every variant
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    mesh::BakeOptions bi = bo;
    bi.normal_map = &ei_normals[i];
    baked.push_back(mesh::bake(mesh::correspond_like(ei[i].mesh, e0_c, names[i]), t, bi, names[i]));
  }
  std::vector<std::vector<pipeline::DetailMaps>> details(variants.size());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    auto o = *variants[v].options;
    o.sigmas = variants[v].sigmas;
    const auto s0 = pipeline::build_scales(target, b0.normal, &b0.support, o);
    for (std::size_t i = 0; i < exprs.size(); ++i) {
      const auto& b = baked[i];
      const auto si = pipeline::build_scales(target, b.normal, &b.support, o);
      pipeline::DetailMaps d;
      if (variants[v].raw) {
        d.sigmas = si.sigmas;
        d.details = pipeline::raw_details(target, si, o);
        for (std::size_t s = 1; s < si.normals.size(); ++s) d.frames.push_back(si.normals[s]);
      } else {
        d = pipeline::extract_expression(target, s0, si, o);
      }
      d.attributes["furrow.template"] = t.name;
      d.attributes["furrow.cancel"] = o.form == ops::CancelForm::frame ? "frame" : "object";
      if (v == 0) pipeline::write_detail_maps(file("detail_" + names[i] + ".exr"), d, o);
      details[v].push_back(std::move(d));
    }
  }
  std::fprintf(stderr,
               "furrow demo: baked and extracted %zu expressions x %zu variants in %.1f s\n",
               exprs.size(), variants.size(), since(t0));

  // 3. The expressions' shapes onto the target (another topology: through the atlas).
  t0 = std::chrono::steady_clock::now();
  std::vector<mesh::Mesh> expression_meshes;
  for (const auto& f : ei) expression_meshes.push_back(f.mesh);
  pipeline::TransferSetup setup = pipeline::prepare_transfer(
      names, details[0], names, t, e0.mesh, e0_c, expression_meshes, f0.mesh, f0_c);
  std::fprintf(stderr, "furrow demo: deformation transfer of %zu shapes in %.1f s\n", exprs.size(),
               since(t0));

  // 4. Every variant per expression at weight 1, against the truth.
  t0 = std::chrono::steady_clock::now();
  pipeline::TransferOptions to;
  to.numerics = dev.numerics();
  to.schedule = dev.schedule();
  to.feather = 0.5;
  to.own_size = size;
  std::vector<Row> rows;
  std::vector<std::vector<map::Map>> shown(exprs.size());  // per expression: pictures
  std::vector<std::vector<std::string>> labels(exprs.size());
  const float error_top = 10.0f;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    std::vector<float> w(exprs.size(), 0.0f);
    w[i] = 1.0f;
    map::Map face_mask;
    map::Map wrinkle_mask, leak_mask;
    const auto measure = [&](const std::string& method, const map::Map& out) {
      Row r;
      r.expression = names[i];
      r.method = method;
      r.face = pipeline::angle_error(out, truth[i], area[i], &face_mask);
      r.wrinkles = pipeline::angle_error(out, truth[i], area[i], &wrinkle_mask);
      r.leak = pipeline::angle_error(out, truth[i], area[i], &leak_mask);
      rows.push_back(r);
    };
    shown[i].push_back(pipeline::shade_normals(truth[i]));
    labels[i].push_back(names[i] + "\ntruth");
    for (std::size_t v = 0; v < variants.size(); ++v) {
      setup.details = details[v];
      setup.form = variants[v].options->form;
      const auto r = pipeline::transfer_frame(target, setup, w, to);
      if (v == 0) {
        // The face: where the atlas reaches in the target's own UVs.
        const map::Map support = mesh::resample_to_own_uvs(setup.target_atlas, r.large_scale_atlas,
                                                           size, 0, "the target");
        face_mask = map::Map(size, size, 1);
        wrinkle_mask = map::Map(size, size, 1);
        leak_mask = map::Map(size, size, 1);
        for (std::size_t k = 0; k < face_mask.texel_count(); ++k) {
          const bool on = support.get(k * 4 + 3) > 0.999f;
          face_mask.set(k, on ? 1.0f : 0.0f);
          wrinkle_mask.set(k, on && wrinkles[i].get(k) > 0.5f ? 1.0f : 0.0f);
          leak_mask.set(k, on && leak_region.get(k) > 0.5f ? 1.0f : 0.0f);
        }
        measure("large scale only", r.large_scale_own);
        shown[i].push_back(pipeline::shade_normals(r.large_scale_own));
        labels[i].push_back("large scale\nonly");
        shown[i].push_back(
            pipeline::value_heat(pipeline::angle_map(r.large_scale_own, truth[i]), error_top));
        labels[i].push_back("its error");
        map::write_exr(file("target_" + names[i] + ".furrow.exr"), r.normal_own, half);
      }
      measure(variants[v].name, r.normal_own);
      if (v == 0 || variants[v].raw) {
        shown[i].push_back(pipeline::shade_normals(r.normal_own));
        labels[i].push_back(variants[v].raw ? "raw details\n(not cancelled)" : "furrow");
        shown[i].push_back(
            pipeline::value_heat(pipeline::angle_map(r.normal_own, truth[i]), error_top));
        labels[i].push_back("its error");
      }
    }
    std::fprintf(stderr, "furrow demo: %s measured (%zu variants) at %.1f s\n", names[i].c_str(),
                 variants.size() + 1, since(t0));
  }
  setup.details = details[0];
  setup.form = ops::CancelForm::frame;

  // 5. The table, the pictures, a short animation, the report.
  std::vector<std::vector<pipeline::SheetCell>> sheet;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    std::vector<pipeline::SheetCell> cells;
    for (std::size_t k = 0; k < shown[i].size(); ++k) cells.push_back({&shown[i][k], labels[i][k]});
    sheet.push_back(std::move(cells));
  }
  const map::Map legend = pipeline::heat_legend(256, 24);
  sheet.push_back({{&legend, "error 0 to 10 deg"}});
  map::write_png(file("comparison.png"),
                 pipeline::contact_sheet(sheet, 256, "furrow demo: the target person"), 8,
                 map::Encoding::value);
  double anim_seconds = 0;
  if (!frames.empty()) {
    FrameLoop loop;
    loop.setup = &setup;
    loop.options = to;
    loop.output.previews = true;
    loop.command = "furrow demo";
    loop.target_path = "target_neutral.obj";
    loop.out_dir = file("frames");
    SequenceSource::Loaded source;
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
    anim_seconds = render_frames(target, loop, source);
  }

  std::ofstream md(file("report.md.tmp"));
  md << "# furrow demo\n\nGround-truth faces (`furrow synth`): an example person (neutral and "
        "brows up, frown, smile; meshes of "
     << e0.mesh.positions.size() << " vertices with detailed normal maps) and a target person ("
     << f0.mesh.positions.size()
     << " vertices, another topology and shape, its own details not given). Maps " << size << " x "
     << size
     << ". The error is the angle between the output and the true normals, area-weighted, in "
        "degrees.\n\n"
     << "- face: where the atlas reaches on the target;\n- wrinkles: the expression's wrinkle "
        "region;\n"
     << "- leak: where the example person's own aging lines are (an uncancelled transfer puts them "
        "on the target).\n\n"
     << "| expression | method | face mean | face 95th | wrinkles mean | wrinkles 95th | leak mean "
        "|\n"
     << "| --- | --- | --- | --- | --- | --- | --- |\n";
  char buf[256];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                  r.expression.c_str(), r.method.c_str(), r.face.mean, r.face.p95, r.wrinkles.mean,
                  r.wrinkles.p95, r.leak.mean);
    md << buf;
  }
  md << "\nMethods: large scale only = deformation transfer, no details (the paper's Figure 4, "
        "left); ";
  for (const auto& v : variants) md << v.name << " = " << v.what << "; ";
  md << "\n\n![comparison](comparison.png)\n\nPer expression: the truth, the large scale only and "
        "its error, "
        "furrow and its error, the raw details and their error (0 to 10 degrees).\n";
  if (!frames.empty())
    md << "\nA " << frames.size()
       << "-frame animation is in `frames/` (normal maps, tangent-space maps, meshes, previews).\n";
  md.close();
  fs::rename(file("report.md.tmp"), file("report.md"));
  // The same as JSON lines, for scripts and tracking.
  {
    std::ofstream js(file("results.jsonl.tmp"));
    for (const auto& r : rows) {
      std::snprintf(buf, sizeof buf,
                    "{\"expression\": \"%s\", \"method\": \"%s\", \"face_mean\": %.4f, "
                    "\"face_p95\": %.4f, \"wrinkles_mean\": %.4f, \"wrinkles_p95\": %.4f, "
                    "\"leak_mean\": %.4f}\n",
                    r.expression.c_str(), r.method.c_str(), r.face.mean, r.face.p95,
                    r.wrinkles.mean, r.wrinkles.p95, r.leak.mean);
      js << buf;
    }
  }
  fs::rename(file("results.jsonl.tmp"), file("results.jsonl"));
  // The table on the terminal too.
  std::fprintf(stderr, "\n%-10s %-18s %10s %10s %10s %10s %10s\n", "expression", "method", "face",
               "face95", "wrinkles", "wrinkle95", "leak");
  for (const auto& r : rows)
    std::fprintf(stderr, "%-10s %-18s %10.2f %10.2f %10.2f %10.2f %10.2f\n", r.expression.c_str(),
                 r.method.c_str(), r.face.mean, r.face.p95, r.wrinkles.mean, r.wrinkles.p95,
                 r.leak.mean);
  std::fprintf(stderr, "\nfurrow demo: done in %.1f s (animation %.1f s); the report is %s\n",
               since(start), anim_seconds, file("report.md").c_str());
  results().path(file("report.md"));
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
