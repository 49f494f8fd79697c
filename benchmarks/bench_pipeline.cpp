// furrow_bench_pipeline [--size N] [--frames F] [--repeats R] [--device SEL] [--json FILE]
//                       [--codec zip|piz|...] [--zip-level 1..9] [--skip-1m] [--host-gathers]
//                       [--writes-at-once] [--ops-one-at-a-time]
//
// The host-and-device side of the method at map size N (default 4096) on generated faces
// (pipeline/synth.hpp, so that nothing is downloaded): correspondence of a 1M-vertex face and
// its binding at N (pipeline::make_binding, the 2M-triangle target of issue 18), the bake and
// the binding of a 1M-triangle face, and frames of animation onto that face (2 expressions blended,
// the deformed target re-baked, details applied, carried into its own UVs, written as a half
// EXR with the named codec, plus the tangent-space map and the mesh as `furrow animate` writes
// them). Each frame's compute (transfer_frame) and writing are timed apart, and the half EXR
// encoding alone, so that the frame's wall time can be read against the encoding's; frames
// run once in sequence and once overlapped (frame k written while k+1 is computed, as
// `furrow animate` runs them). Median, min and max ms, table and JSON lines. --host-gathers:
// the binding's gathers, the own UVs and the tangent-space map on the host (their A/B).
// --writes-at-once: the take's files of a frame written at once, a graph of their own (the A/B).
// --ops-one-at-a-time: the take's frames computed as their ops one call at a time
// (RenderOptions::frame_ops_one_at_a_time), the A/B of a frame's one graph.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/map.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/render.hpp"
#include "furrow/pipeline/synth.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "take_report.hpp"

using namespace furrow;
namespace synth = pipeline::synth;
namespace fs = std::filesystem;

namespace {

struct Stats {
  double median = 0, min = 0, max = 0;
  static Stats of(std::vector<double> ms) {
    std::sort(ms.begin(), ms.end());
    return {ms[ms.size() / 2], ms.front(), ms.back()};
  }
};

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

double time_once(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return ms_since(t0);
}

// A person whose mesh grid has about `vertices` vertices (the face's aspect kept).
synth::Person with_vertices(synth::Person p, double vertices) {
  const double aspect = double(p.columns) / p.rows;
  p.rows = int(std::sqrt(vertices / aspect) + 0.5);
  p.columns = int(aspect * p.rows + 0.5);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_MAX, 0);  // as tools/furrow/main.cpp: keep freed maps in the process
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  int size = 4096, frames = 4, repeats = 3;
  bool skip_1m = false, host_gathers = false, writes_at_once = false, one_at_a_time = false;
  std::string device, json, codec = "zip";
  int zip_level = 0;  // OpenEXR's default
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--skip-1m")
      skip_1m = true;
    else if (a == "--host-gathers")
      host_gathers = true;
    else if (a == "--writes-at-once")
      writes_at_once = true;
    else if (a == "--ops-one-at-a-time")
      one_at_a_time = true;
    else if (a == "--size" && has_value)
      size = std::atoi(argv[++i]);
    else if (a == "--frames" && has_value)
      frames = std::atoi(argv[++i]);
    else if (a == "--repeats" && has_value)
      repeats = std::atoi(argv[++i]);
    else if (a == "--device" && has_value)
      device = argv[++i];
    else if (a == "--json" && has_value)
      json = argv[++i];
    else if (a == "--codec" && has_value)
      codec = argv[++i];
    else if (a == "--zip-level" && has_value)
      zip_level = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "furrow_bench_pipeline: unknown option or missing value: %s\n", argv[i]);
      return 2;
    }
  }
  if (size < 256 || frames < 3 || repeats < 1) {
    std::fprintf(stderr,
                 "furrow_bench_pipeline: expected --size >= 256, --frames >= 3, --repeats >= 1\n");
    return 2;
  }
  furrow::opencl::Runtime rt(furrow::opencl::RuntimeOptions{device, ""});
  // OpenEXR's codec threads as every command sets them (--threads: the core count).
  map::set_exr_threads(int(std::max(1u, std::thread::hardware_concurrency())));
  graph::Executor ex({&rt});
  const ops::Target target(ex);
  const mesh::FaceTemplate& t = mesh::default_face_template();
  map::ExrWriteOptions half;
  half.precision = map::Precision::f16;
  half.compression = map::parse_exr_compression(codec);
  half.zip_level = zip_level;
  const ops::ProfileChoice profile = ops::load_profile(rt.info());  // as every command does
  std::printf(
      "device: %s, maps %dx%d, %d frames, EXR codec %s (zip level %s), tuning profile: %s\n",
      rt.info().name.c_str(), size, size, frames, codec.c_str(),
      zip_level ? std::to_string(zip_level).c_str() : "OpenEXR's", ops::to_string(profile.match));
  std::ofstream out;
  if (!json.empty()) out.open(json, std::ios::app);
  std::printf("%-44s %10s %9s %9s %12s\n", "step", "median ms", "min", "max", "per second");
  auto report = [&](const std::string& name, const Stats& s, const std::string& rate_unit,
                    double per, const std::string& extra = "") {
    const double rate = per / (s.median / 1e3);
    std::printf("%-44s %10.1f %9.1f %9.1f %8.2f %s %s\n", name.c_str(), s.median, s.min, s.max,
                rate, rate_unit.c_str(), extra.c_str());
    std::fflush(stdout);
    if (out)
      out << "{\"op\":\"" << name << "\",\"size\":" << size << ",\"median_ms\":" << s.median
          << ",\"min_ms\":" << s.min << ",\"max_ms\":" << s.max << ",\"per_second\":" << rate
          << ",\"unit\":\"" << rate_unit << "\"}\n";
  };

  // Binding a target at this size (pipeline::make_binding, as the first frame of a take makes
  // it), timed once, with its size and, at 4096, the 10 s target.
  const auto report_binding = [&](const pipeline::TransferSetup& s) {
    const pipeline::TransferOptions o;
    std::size_t bytes = 0;
    const double ms = time_once([&] {
      bytes = pipeline::make_binding(s, size, size, o.padding, o.feather, false).bytes();
    });
    char extra[96];
    std::snprintf(
        extra, sizeof extra, "binding %.0f MB%s", double(bytes) / 1e6,
        size == 4096 ? (ms <= 10000 ? " (target 10 s: met)" : " (target 10 s: missed)") : "");
    report("bind, " + std::to_string(s.target.triangles.size()) + " triangles", {ms, ms, ms},
           "Mtri/s", double(s.target.triangles.size()) / 1e6, extra);
  };

  // The faces: the example person at its own resolution (a capture's mesh), the target at
  // about 512k vertices (1M triangles, a 4K scan's mesh).
  const synth::Person ex_p = synth::example_person();
  const synth::Person tg_p = with_vertices(synth::target_person(), 512000);
  const std::vector<synth::Expression> exprs{synth::Expression::brows_up, synth::Expression::smile};
  std::vector<std::string> names;
  for (auto e : exprs) names.push_back(synth::to_string(e));
  auto t0 = std::chrono::steady_clock::now();
  const synth::Face e0 = synth::make_face(ex_p, synth::Expression::neutral, t);
  std::vector<synth::Face> ei;
  for (auto e : exprs) ei.push_back(synth::make_face(ex_p, e, t));
  const synth::Face f0 = synth::make_face(tg_p, synth::Expression::neutral, t);
  std::printf("(setup: faces of %zu and %zu vertices, %zu target triangles, in %.1f s)\n",
              e0.mesh.positions.size(), f0.mesh.positions.size(), f0.mesh.triangles.size(),
              ms_since(t0) / 1e3);

  if (!skip_1m) {
    const synth::Face big = synth::make_face(with_vertices(synth::target_person(), 1.0e6),
                                             synth::Expression::neutral, t);
    mesh::Correspondence big_c;
    const double ms = time_once([&] { big_c = synth::correspond(big, t, "the 1M-vertex face"); });
    report("correspond, " + std::to_string(big.mesh.positions.size()) + " vertices", {ms, ms, ms},
           "Mvert/s", double(big.mesh.positions.size()) / 1e6);
    for (const auto& [name, seconds] : big_c.report.stages)
      std::printf("  correspond stage %-24s %8.2f s\n", name.c_str(), seconds);
    // Binding it (issue 18: a 2M-triangle target at 4096 in at most 10 s here): the tables a
    // take's first frame makes once for every later one, in the atlas and the own UVs.
    pipeline::TransferSetup big_s;
    big_s.face_template = &t;
    big_s.target = big.mesh;
    big_s.target_atlas = big_c;
    big_s.skin = mesh::skin_triangles(big.mesh, big_c);
    report_binding(big_s);
  }
  mesh::Correspondence e0_c, f0_c;
  const double ct = time_once([&] { f0_c = synth::correspond(f0, t, "the target"); });
  report("correspond, " + std::to_string(f0.mesh.positions.size()) + " vertices", {ct, ct, ct},
         "Mvert/s", double(f0.mesh.positions.size()) / 1e6);
  e0_c = synth::correspond(e0, t, "the example");

  mesh::BakeOptions bo;
  bo.size = size;
  bo.feather = 0.5;
  {
    std::vector<double> ms;
    for (int r = 0; r < repeats; ++r)
      ms.push_back(time_once([&] { (void)mesh::bake(f0_c, t, bo, "the target"); }));
    report("bake, " + std::to_string(f0.mesh.triangles.size()) + " triangles", Stats::of(ms),
           "Mpix/s", double(size) * size / 1e6);
  }

  // The example's maps and details (setup, untimed here: bench_ops times extraction).
  t0 = std::chrono::steady_clock::now();
  const map::Map n0 = synth::true_normals(ex_p, synth::Expression::neutral, size, true);
  mesh::BakeOptions b0 = bo;
  b0.normal_map = &n0;
  pipeline::ExtractOptions eo;
  eo.schedule = profile.profile.schedule;
  std::vector<map::Map> expression_normals;
  std::vector<mesh::Mesh> expression_meshes;
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    expression_normals.push_back(synth::true_normals(ex_p, exprs[i], size, true));
    expression_meshes.push_back(ei[i].mesh);
  }
  std::vector<const map::Map*> normal_maps;
  for (const auto& n : expression_normals) normal_maps.push_back(&n);
  auto baked = pipeline::bake_examples(t, e0_c, names, expression_meshes, b0, normal_maps);
  // The default path's large scale (docs/method.md 4.1).
  auto large = pipeline::split_examples(e0.mesh, e0_c, names, expression_meshes,
                                        pipeline::coarsest_sigma(baked, eo), {});
  pipeline::bake_large_scale(baked, large, t, e0_c, b0);
  auto details = pipeline::extract_details(target, baked, t, eo);
  pipeline::TransferSources sources{&t, &large.neutral, &e0_c, {}, &f0.mesh, &f0_c};
  for (std::size_t i = 0; i < exprs.size(); ++i)
    sources.expressions.push_back(
        {names[i], std::move(details[i]), names[i], std::move(large.expressions[i])});
  const pipeline::TransferSetup setup = pipeline::prepare_transfer(std::move(sources));
  std::printf("(setup: example maps, details and deformation transfer in %.1f s)\n",
              ms_since(t0) / 1e3);
  report_binding(setup);

  // Frames: compute and writing apart, then the EXR encoding alone.
  const fs::path scratch = fs::temp_directory_path() / "furrow-bench-pipeline";
  fs::create_directories(scratch);
  pipeline::TransferOptions to;
  to.own_size = size;
  to.schedule = profile.profile.schedule;
  to.host_gathers = host_gathers;
  pipeline::FrameOutputOptions fo;
  fo.compression = half.compression;  // the frames' files in the named codec too
  fo.zip_level = zip_level;
  auto weights_of = [&](int f) {
    const float a = float(f + 1) / float(frames);
    return std::vector<float>{0.8f * a, 0.6f * (1 - a) + 0.2f};
  };
  // Warm-up: the program builds, and the binding of the target (TransferSetup::Binding), which
  // the first frame makes for every later one.
  const double first =
      time_once([&] { (void)pipeline::transfer_frame(target, setup, weights_of(0), to); });
  std::size_t binding_bytes = 0;
  for (const auto& [key, b] : setup.bindings->by_key) binding_bytes += b->bytes();
  std::vector<double> compute, write, encode, sequential;
  pipeline::TransferResult last;
  for (int f = 0; f < frames; ++f) {
    const auto start = std::chrono::steady_clock::now();
    pipeline::TransferResult r;
    compute.push_back(
        time_once([&] { r = pipeline::transfer_frame(target, setup, weights_of(f), to); }));
    write.push_back(time_once(
        [&] { pipeline::write_frame(scratch.string(), f, setup.target, r, fo, &setup.skin); }));
    sequential.push_back(ms_since(start));
    last = std::move(r);
  }
  // The same frames with the target corresponded, baked and resampled anew each frame, as
  // before it was bound once per setup and the details became one graph
  // (TransferOptions::reference).
  std::vector<double> compute_anew;
  {
    pipeline::TransferOptions anew = to;
    anew.reference = true;
    for (int f = 0; f < frames; ++f)
      compute_anew.push_back(
          time_once([&] { (void)pipeline::transfer_frame(target, setup, weights_of(f), anew); }));
  }
  for (int f = 0; f < frames; ++f)
    encode.push_back(time_once(
        [&] { map::write_exr((scratch / "alone.exr").string(), last.normal_own, half); }));
  // Overlapped: frame k written on another thread while k+1 is computed.
  std::vector<double> overlapped;
  {
    std::future<void> writing;
    auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      auto r = std::make_shared<pipeline::TransferResult>(
          pipeline::transfer_frame(target, setup, weights_of(f), to));
      if (writing.valid()) writing.get();
      writing = std::async(std::launch::async, [&, r, f] {
        pipeline::write_frame(scratch.string(), f, setup.target, *r, fo, &setup.skin);
      });
      if (f > 0) overlapped.push_back(ms_since(start)), start = std::chrono::steady_clock::now();
    }
    writing.get();
    overlapped.push_back(ms_since(start));
  }
  const Stats c = Stats::of(compute), w = Stats::of(write), e = Stats::of(encode),
              s = Stats::of(sequential), o = Stats::of(overlapped);
  char ratio[96];
  const Stats a = Stats::of(compute_anew);
  std::snprintf(ratio, sizeof ratio, "binding %.0f MB", double(binding_bytes) / 1e6);
  report("frame: the first (binds the target)", {first, first, first}, "frames/s", 1, ratio);
  report("frame: compute (transfer_frame)", c, "frames/s", 1);
  std::snprintf(ratio, sizeof ratio, "x bound %.2f", a.median / c.median);
  report("frame: compute, reference path", a, "frames/s", 1, ratio);
  report("frame: write (ts map, 2 half EXRs, OBJ)", w, "frames/s", 1);
  report("frame: half EXR alone (" + codec + ")", e, "frames/s", 1);
  std::snprintf(ratio, sizeof ratio, "x EXR alone %.2f (target 1.2)", s.median / e.median);
  report("frame: wall, in sequence", s, "frames/s", 1, ratio);
  std::snprintf(ratio, sizeof ratio, "x EXR alone %.2f (target 1.2)", o.median / e.median);
  report("frame: wall, write overlapped", o, "frames/s", 1, ratio);

  // The take as `furrow animate` runs it (pipeline::render_sequence: one graph, frames computed
  // ahead of the one being written), traced, its steady state read back from the trace. The
  // setup's binding is made already (by the frames above).
  {
    graph::ExecutorOptions traced_options;
    traced_options.trace = true;
    graph::Executor traced({&rt}, traced_options);
    pipeline::LoadedSequence take;
    take.sequence.names = names;
    take.sequence.source = "furrow_bench_pipeline";
    for (int f = 0; f < frames; ++f) {
      take.sequence.frames.push_back(f + 1);
      take.sequence.weights.push_back(weights_of(f));
    }
    pipeline::RenderOptions ro;
    ro.transfer = to;
    ro.output = fo;
    ro.write_steps_at_once = writes_at_once;
    ro.frame_ops_one_at_a_time = one_at_a_time;
    ro.out_dir = (scratch / "take").string();
    bench::FrameMarks marks;
    // The host maps the take holds beyond what the setup holds (the details, the binding's
    // maps, the last frame above): the frames in flight and their writing.
    const std::size_t held_before = map::MapMemory::live_bytes();
    map::MapMemory::reset_peak();
    const double rss_before = bench::rss_mb();
    bench::reset_peak_rss();
    pipeline::render_sequence(ops::Target(traced), setup, take, ro,
                              {[&](std::size_t done, std::size_t, const std::string&) {
                                 if (done > 0) marks.mark();
                               },
                               {},
                               {}});
    std::printf("\nthe take: %d frames through pipeline::render_sequence, traced\n", frames);
    const double beyond_mb =
        double(map::MapMemory::peak_bytes() - std::min(held_before, map::MapMemory::peak_bytes())) /
        1e6;
    std::printf(
        "host maps beyond the setup's (%.0f MB), at most  %10.0f MB%s\n", double(held_before) / 1e6,
        beyond_mb,
        size == 4096 ? (beyond_mb <= 1000 ? " (target 1 GB: met)" : " (target 1 GB: missed)") : "");
    // The whole process, the device's buffers included (host memory on a CPU device).
    const double rss_peak = bench::peak_rss_mb();
    std::printf("resident memory during the take, at most %10.0f MB: %.0f MB above its start\n",
                rss_peak, rss_peak - rss_before);
    const auto take_row = [&](const std::string& name, double ms, const std::string& note) {
      if (name.rfind("frame:", 0) == 0)
        return report("take " + name, {ms, ms, ms}, "frames/s", 1, note);
      std::printf("%-44s %10.1f %s\n", name.c_str(), ms, note.c_str());
    };
    // Before this version's binding and one graph: 14.7 s a frame at 4096 (README).
    bench::report_take(traced.totals().trace, std::size_t(frames), marks, rt.info().type == "CPU",
                       int(std::max(1u, std::thread::hardware_concurrency())), take_row,
                       size == 4096 ? 14700.0 / 5 : 0, "5x faster than 14.7 s");
  }
  fs::remove_all(scratch);
  return 0;
}
