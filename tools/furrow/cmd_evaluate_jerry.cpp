// furrow evaluate-jerry: the real-face half of the ground-truth evaluation (issue 7,
// docs/method.md "Ground-truth evaluation"):
// Jerry the Ogre's sculpted expressions are the truth; the coarse capture of each is the
// detailed rest shape moved by the smoothed motion, rest + smooth(expression) - smooth(rest),
// smoothed enough to remove the wrinkles. furrow's details (extracted from the examples) are
// applied to that capture and compared with the sculpt, as are the baselines.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/smooth.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "furrow/pipeline/metrics.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;

int cmd_evaluate_jerry(const Args& args) {
  po::options_description options("furrow evaluate-jerry");
  std::string data = "../shared/data/jerry", landmarks = "examples/jerry.landmarks.json",
              out_dir = "jerry-evaluation";
  int size = 1024;
  double time = 2e-5;
  int iterations = 10;
  std::vector<float> sigmas{4, 12, 36};
  DeviceOptions dev;
  options.add_options()  //
      ("data", po::value(&data)->default_value(data, shown(data)),
       "the folder with bs_rest.obj and the expressions")  //
      ("landmarks", po::value(&landmarks)->default_value(landmarks, shown(landmarks)),
       "Jerry's landmark file")  //
      ("output,o", po::value(&out_dir)->default_value(out_dir, shown(out_dir)),
       "folder for the report")                                                 //
      ("size", po::value(&size)->default_value(size, shown(size)), "map size")  //
      ("smooth-time", po::value(&time)->default_value(time, shown(time)),
       "smoothing of the coarse captures")  //
      ("iterations", po::value(&iterations)->default_value(iterations, shown(iterations)),
       "smoothing iterations");
  dev.add_to(options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow evaluate-jerry [--data DIR] [-o DIR]",
                  "furrow evaluate-jerry --data ../shared/data/jerry -o jerry-evaluation"))
    return 0;
  if (!fs::exists(fs::path(data) / "bs_rest.obj")) {
    std::fprintf(stderr, "furrow evaluate-jerry: skipped: %s/bs_rest.obj is not here\n",
                 data.c_str());
    return 0;
  }
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  dev.open();
  const ops::Target target(dev.executor());
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const auto path = [&](const std::string& n) {
    return (fs::path(data) / ("bs_" + n + ".obj")).string();
  };
  const mesh::Mesh rest = mesh::read_mesh(path("rest"));
  const std::vector<std::string> names{"smile", "blink", "ears"};
  std::vector<mesh::Mesh> sculpt;
  for (const auto& n : names) sculpt.push_back(mesh::read_mesh(path(n)));
  pipeline::FacePlacement placement;
  placement.landmarks = landmarks;
  const mesh::Correspondence rest_c = pipeline::place_in_atlas(rest, path("rest"), t, placement);

  // The examples' details (the sculpts in the atlas, cancelled against the rest).
  pipeline::ExtractOptions eo;
  eo.sigmas = sigmas;
  eo.numerics = dev.numerics();
  eo.schedule = dev.schedule();
  mesh::BakeOptions bo;
  bo.size = size;
  bo.feather = 5.0 / 190.0;  // 5 mm; Jerry's units are about 19 cm
  const auto baked = pipeline::bake_examples(t, rest_c, names, sculpt, bo);
  const auto details = pipeline::extract_details(target, baked, t, eo);
  const auto raw = pipeline::extract_details(target, baked, t, eo, pipeline::DetailKind::raw);
  pipeline::TransferSources sources{&t, &rest, &rest_c, {}, &rest, &rest_c};
  for (std::size_t i = 0; i < names.size(); ++i)
    sources.expressions.push_back({names[i], details[i], names[i], sculpt[i]});
  pipeline::TransferSetup setup = pipeline::prepare_transfer(std::move(sources));
  pipeline::TransferOptions to;
  to.numerics = dev.numerics();
  to.schedule = dev.schedule();
  to.feather = bo.feather;
  to.own_size = size;

  // Per expression: the coarse capture, the truth (the sculpt's normals in Jerry's UVs), the
  // methods; the wrinkle region is where the sculpt's normals differ from the capture's by more
  // than 2 degrees.
  const auto rest_smooth = mesh::smooth_shape(rest, time, iterations, "the rest");
  std::ofstream md(fs::path(out_dir) / "report.md");
  md << "# furrow on Jerry the Ogre\n\nThe sculpted expressions are the truth; the coarse capture "
        "of "
        "each is rest + smooth(expression) - smooth(rest) (mean curvature flow, time "
     << time << ", " << iterations << " iterations); sigmas 4, 12, 36 texels; maps " << size
     << ". Angle to the sculpt's normals, area-weighted (degrees).\n\n"
     << "| expression | method | face mean | face 95th | wrinkle region mean | wrinkle region 95th "
        "|\n"
     << "| --- | --- | --- | --- | --- | --- |\n";
  std::fprintf(stderr, "\n%-8s %-18s %10s %10s %10s %10s\n", "", "method", "face", "face95",
               "wrinkles", "wrinkle95");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto smooth_e = mesh::smooth_shape(sculpt[i], time, iterations, names[i]);
    pipeline::CaptureFrame capture;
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
    const auto ours = pipeline::transfer_frame(target, setup, w, to, &capture);
    setup.details = raw;
    const auto theirs = pipeline::transfer_frame(target, setup, w, to, &capture);
    setup.details = details;
    const map::Map support =
        mesh::resample_to_own_uvs(setup.target_atlas, ours.large_scale_atlas, size, 0, "Jerry");
    map::Map face(size, size, 1), wr(size, size, 1);
    const map::Map diff = pipeline::angle_map(ours.large_scale_own, truth);
    for (std::size_t k = 0; k < face.texel_count(); ++k) {
      const bool on = support.get(k * 4 + 3) > 0.999f && truth_b.support.get(k) > 0.5f;
      face.set(k, on ? 1.0f : 0.0f);
      wr.set(k, on && diff.get(k) > 2.0f ? 1.0f : 0.0f);
    }
    const std::pair<const char*, const map::Map*> methods[] = {
        {"large scale only", &ours.large_scale_own},
        {"raw details", &theirs.normal_own},
        {"furrow", &ours.normal_own}};
    for (const auto& [m, n] : methods) {
      const auto f = pipeline::angle_error(*n, truth, area, &face);
      const auto r = pipeline::angle_error(*n, truth, area, &wr);
      char buf[200];
      std::snprintf(buf, sizeof buf, "| %s | %s | %.2f | %.2f | %.2f | %.2f |\n", names[i].c_str(),
                    m, f.mean, f.p95, r.mean, r.p95);
      md << buf;
      std::fprintf(stderr, "%-8s %-18s %10.2f %10.2f %10.2f %10.2f\n", names[i].c_str(), m, f.mean,
                   f.p95, r.mean, r.p95);
    }
    map::write_png((fs::path(out_dir) / (names[i] + ".furrow.png")).string(),
                   pipeline::shade_normals(ours.normal_own), 8, map::Encoding::value);
    map::write_png((fs::path(out_dir) / (names[i] + ".truth.png")).string(),
                   pipeline::shade_normals(truth), 8, map::Encoding::value);
  }
  std::fprintf(stderr, "\nfurrow evaluate-jerry: done in %.1f s; the report is %s/report.md\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
               out_dir.c_str());
  dev.finish();
  results().path((fs::path(out_dir) / "report.md").string());
  return 0;
}

}  // namespace furrow::tools
