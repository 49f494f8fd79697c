// furrow_bench_take JOB.json [--frames RANGE] [--size N] [--device SEL] [--writes-at-once]
//                  [--host-gathers] [--ops-one-at-a-time] [--json FILE]
//                  [--trace-picture FILE.png] [--frame-picture FILE.png]
//
// A whole take as `furrow run` converts it (pipeline::run_job: the setup, then the take as one
// graph), traced, and read back from its trace: the setup's stages, and per steady-state frame
// (every frame after the first, which binds the target) the wall time, each stage's time (the
// frame's compute and its parts, the writing, the device's kernels) and how much of the
// machine the frames kept busy: wall per frame against (host busy + device busy) / cores, the
// CPU time of the process standing for both on a CPU device (where the device's work is the
// host's cores too). Frames per second, table and JSON lines. The job's outputs go to a scratch
// folder; previews and the sheet are off. --trace-picture draws three steady frames of the
// trace (from the second frame's compute to the fourth's writing); --frame-picture one steady
// frame's compute (the third frame's), its own graph's device and host tasks, beside the
// writing of the frame before. --host-gathers runs the
// binding's gathers, the resampling into the own UVs and the tangent-space encoding on the host
// (TransferOptions::host_gathers), the A/B of their device ops. --ops-one-at-a-time makes each
// frame's compute its ops one call at a time (RenderOptions::frame_ops_one_at_a_time), the A/B
// of a frame's one graph (pipeline/frame_graph.hpp).
//
// The README's take: furrow_bench_take examples/ict-to-identity000.json --frames 1-40
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/job.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "furrow/pipeline/trace_picture.hpp"
#include "take_report.hpp"

using namespace furrow;
namespace fs = std::filesystem;

int main(int argc, char** argv) try {
  std::string job_path, frames, device = "cpu", json, picture, frame_picture;
  int size = 0;
  bool writes_at_once = false;  // a frame's files at once, a graph of their own (the A/B)
  bool host_gathers = false;    // the gathers on the host (the A/B of ops/gather.hpp)
  bool one_at_a_time = false;   // a frame's ops one call at a time (the A/B of its one graph)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--frames" && has_value)
      frames = argv[++i];
    else if (a == "--writes-at-once")
      writes_at_once = true;
    else if (a == "--host-gathers")
      host_gathers = true;
    else if (a == "--ops-one-at-a-time")
      one_at_a_time = true;
    else if (a == "--size" && has_value)
      size = std::atoi(argv[++i]);
    else if (a == "--device" && has_value)
      device = argv[++i];
    else if (a == "--json" && has_value)
      json = argv[++i];
    else if (a == "--trace-picture" && has_value)
      picture = argv[++i];
    else if (a == "--frame-picture" && has_value)
      frame_picture = argv[++i];
    else if (a.rfind("--", 0) != 0 && job_path.empty())
      job_path = a;
    else {
      std::fprintf(stderr, "furrow_bench_take: unknown option or missing value: %s\n", argv[i]);
      return 2;
    }
  }
  if (job_path.empty()) {
    std::fprintf(stderr,
                 "usage: furrow_bench_take JOB.json [--frames RANGE] [--size N] [--device SEL] "
                 "[--writes-at-once] [--host-gathers] [--ops-one-at-a-time] [--json FILE] "
                 "[--trace-picture FILE.png] [--frame-picture FILE.png]\n");
    return 2;
  }
  pipeline::Job job = pipeline::read_job(job_path);
  if (!frames.empty()) job.sequence.frames = frames;
  if (size > 0) job.map_size = size;
  job.write_steps_at_once = writes_at_once;
  job.transfer.host_gathers = host_gathers;
  job.frame_ops_one_at_a_time = one_at_a_time;
  const fs::path scratch = fs::temp_directory_path() / "furrow-bench-take";
  fs::remove_all(scratch);
  job.output_folder = scratch.string();
  job.output.previews = false;
  job.sheet.clear();
  job.keep_intermediates = false;

  // One device, or several of one kind as `furrow --device 0,1|all` takes them.
  std::vector<std::unique_ptr<opencl::Runtime>> runtimes;
  const auto listed = opencl::list_devices();
  for (int index : opencl::select_devices(listed, opencl::device_selector(device)))
    runtimes.push_back(std::make_unique<opencl::Runtime>(listed.at(std::size_t(index))));
  std::vector<opencl::Runtime*> devices;
  for (const auto& r : runtimes) devices.push_back(r.get());
  const opencl::Runtime& rt = *devices.front();
  // OpenEXR's codec threads as every command sets them (--threads: the core count).
  map::set_exr_threads(int(std::max(1u, std::thread::hardware_concurrency())));
  graph::ExecutorOptions eo;
  eo.trace = true;
  graph::Executor ex(devices, eo);
  const ops::ProfileChoice profile = ops::load_profile(rt.info());
  job.extract.schedule = job.transfer.schedule = profile.profile.schedule;
  const bool cpu_device = rt.info().type == "CPU";
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));

  bench::FrameMarks marks;  // the process's CPU time at each frame written
  const auto t0 = std::chrono::steady_clock::now();
  pipeline::JobCallbacks callbacks;
  callbacks.progress = [&](std::size_t done, std::size_t, const std::string&) {
    if (done > 0) marks.mark();
  };
  const auto r = pipeline::run_job(ops::Target(ex), job, callbacks);
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::remove_all(scratch);
  if (r.frames < 3) {
    std::fprintf(stderr, "furrow_bench_take: %zu frames; a steady state needs 3 or more\n",
                 r.frames);
    return 2;
  }

  const auto& trace = ex.totals().trace;
  std::printf("device: %s, %d cores, atlas %d, %zu expressions, %zu frames, tuning profile: %s\n",
              rt.info().name.c_str(), cores, job.map_size, job.expressions.size(), r.frames,
              ops::to_string(profile.match));
  std::ofstream out;
  if (!json.empty()) out.open(json, std::ios::app);
  const auto row = [&](const std::string& name, double ms, const std::string& extra = "") {
    std::printf("%-46s %10.1f ms %s\n", name.c_str(), ms, extra.c_str());
    if (out)
      out << "{\"op\":\"take: " << name << "\",\"size\":" << job.map_size << ",\"median_ms\":" << ms
          << ",\"frames\":" << r.frames << "}\n";
  };

  // The setup's stages, on the host track, once each.
  std::printf("\nsetup (once per take)\n");
  for (const auto& e : trace)
    if (e.track == "host main" && e.name != "load the sequence" && e.name.rfind("preview", 0) != 0)
      if (e.name == "setup" || e.name.rfind("correspond", 0) == 0 || e.name.rfind("bake", 0) == 0 ||
          e.name.rfind("extract", 0) == 0 || e.name.rfind("split", 0) == 0 ||
          e.name.rfind("transfer", 0) == 0 || e.name.rfind("replay", 0) == 0)
        row("  " + e.name, (e.end_us - e.start_us) / 1e3);

  bench::report_take(
      trace, r.frames, marks, cpu_device, cores,
      [&](const std::string& n, double ms, const std::string& note) { row(n, ms, note); },
      job.map_size <= 1024 ? 200 : 0, "0.2 s at 1024");
  // The k-th start (or end) of the host tasks named `prefix`..., in time order.
  const auto nth = [&](const std::string& prefix, std::size_t k, bool end) {
    std::vector<double> at;
    for (const auto& e : trace)
      if (e.name.rfind(prefix, 0) == 0 && e.track.rfind("host worker", 0) == 0)
        at.push_back(end ? e.end_us : e.start_us);
    std::sort(at.begin(), at.end());
    return at.at(std::min(k, at.size() - 1));
  };
  // The events clipped to [a, b], from a.
  const auto window = [&](double a, double b) {
    std::vector<graph::TraceEvent> in;
    for (auto e : trace) {
      if (e.end_us <= a || e.start_us >= b) continue;
      e.queued_us = std::max(e.queued_us, a) - a;
      e.start_us = std::max(e.start_us, a) - a;
      e.end_us = std::min(e.end_us, b) - a;
      in.push_back(std::move(e));
    }
    return in;
  };
  if (!picture.empty()) {
    // Three frames of the steady state: events clipped to [frame 2's compute, frame 4's write].
    map::write_png(picture, pipeline::trace_picture(
                                window(nth("frame ", 1, false), nth("write frame ", 3, true))));
    std::printf("trace picture of three steady frames: %s\n", picture.c_str());
  }
  if (!frame_picture.empty()) {
    // The third frame's compute, start to end ("frame N" but not "frame N's ..." spans).
    std::vector<std::pair<double, double>> computes;
    for (const auto& e : trace)
      if (e.name.rfind("frame ", 0) == 0 &&
          e.name.find_first_not_of("0123456789", 6) == std::string::npos &&
          e.track.rfind("host worker", 0) == 0)
        computes.push_back({e.start_us, e.end_us});
    std::sort(computes.begin(), computes.end());
    const auto [a, b] = computes.at(std::min<std::size_t>(2, computes.size() - 1));
    map::write_png(frame_picture, pipeline::trace_picture(window(a, b)));
    std::printf("trace picture of one steady frame's compute: %s\n", frame_picture.c_str());
  }
  std::printf("whole run %.1f s (frames %.1f s)\n", total_s, r.frames_seconds);
  return 0;
} catch (const furrow::Error& e) {
  std::fprintf(stderr, "furrow_bench_take: %s\n", e.what());
  return int(e.code());
}
