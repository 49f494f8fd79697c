// furrow_bench_take JOB.json [--frames RANGE] [--size N] [--device SEL] [--json FILE]
//
// A whole take as `furrow run` converts it (pipeline::run_job: the setup, then the take as one
// graph), traced, and read back from its trace: the setup's stages, and per steady-state frame
// (every frame after the first, which binds the target) the wall time, each stage's time (the
// frame's compute and its parts, the writing, the device's kernels) and how much of the
// machine the frames kept busy: wall per frame against (host busy + device busy) / cores, the
// CPU time of the process standing for both on a CPU device (where the device's work is the
// host's cores too). Frames per second, table and JSON lines. The job's outputs go to a scratch
// folder; previews and the sheet are off.
//
// The README's take: furrow_bench_take examples/ict-to-identity000.json --frames 1-40
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/job.hpp"
#include "furrow/pipeline/run_job.hpp"

using namespace furrow;
namespace fs = std::filesystem;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A trace event's name with its numbers as N: "write frame 12" -> "write frame N".
std::string stage_of(const std::string& name) {
  static const std::regex digits("[0-9]+");
  return std::regex_replace(name, digits, "N");
}

double overlap_us(const graph::TraceEvent& e, double a, double b) {
  return std::max(0.0, std::min(e.end_us, b) - std::max(e.start_us, a));
}

}  // namespace

int main(int argc, char** argv) try {
  std::string job_path, frames, device = "cpu", json;
  int size = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--frames" && has_value)
      frames = argv[++i];
    else if (a == "--size" && has_value)
      size = std::atoi(argv[++i]);
    else if (a == "--device" && has_value)
      device = argv[++i];
    else if (a == "--json" && has_value)
      json = argv[++i];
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
                 "[--json FILE]\n");
    return 2;
  }
  pipeline::Job job = pipeline::read_job(job_path);
  if (!frames.empty()) job.sequence.frames = frames;
  if (size > 0) job.map_size = size;
  const fs::path scratch = fs::temp_directory_path() / "furrow-bench-take";
  fs::remove_all(scratch);
  job.output_folder = scratch.string();
  job.output.previews = false;
  job.sheet.clear();
  job.keep_intermediates = false;

  opencl::Runtime rt(opencl::RuntimeOptions{device, ""});
  graph::ExecutorOptions eo;
  eo.trace = true;
  graph::Executor ex({&rt}, eo);
  const ops::ProfileChoice profile = ops::load_profile(rt.info());
  job.extract.schedule = job.transfer.schedule = profile.profile.schedule;
  const bool cpu_device = rt.info().type == "CPU";
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));

  // Per frame written: when, and the process's CPU time then.
  std::mutex mutex;
  std::vector<std::pair<double, double>> marks;  // (cpu s, wall s)
  const auto t0 = std::chrono::steady_clock::now();
  pipeline::JobCallbacks callbacks;
  callbacks.progress = [&](std::size_t done, std::size_t, const std::string&) {
    if (done == 0) return;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(mutex);
    marks.emplace_back(cpu_seconds(), wall);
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

  // The steady state: from the first frame's writing done to the last's.
  double first_end = 1e300, last_end = 0, bind_ms = 0;
  for (const auto& e : trace) {
    if (e.name.rfind("write frame ", 0) == 0) {
      first_end = std::min(first_end, e.end_us);
      last_end = std::max(last_end, e.end_us);
    }
    if (e.name == "bind the target") bind_ms += (e.end_us - e.start_us) / 1e3;
  }
  const double steady_frames = double(r.frames - 1);
  const double wall_ms = (last_end - first_end) / 1e3 / steady_frames;
  std::map<std::string, double> stage_ms;  // per frame, inside the window
  double device_busy_ms = 0;
  for (const auto& e : trace) {
    const double in = overlap_us(e, first_end, last_end) / 1e3 / steady_frames;
    if (in <= 0) continue;
    const bool on_device = e.track.rfind("device", 0) == 0;
    if (on_device) device_busy_ms += in;
    stage_ms[(on_device ? "device: " : "") + stage_of(e.name)] += in;
  }
  std::lock_guard<std::mutex> lock(mutex);
  const double cpu_ms = (marks.back().first - marks.front().first) * 1e3 / steady_frames;
  // On a CPU device the device's work is CPU time already; elsewhere it adds.
  const double busy_ms = cpu_device ? cpu_ms : cpu_ms + device_busy_ms;
  const double explained = busy_ms / cores;

  std::printf("\nper frame, steady state (%zu frames after the first)\n", r.frames - 1);
  std::vector<std::pair<std::string, double>> stages(stage_ms.begin(), stage_ms.end());
  std::sort(stages.begin(), stages.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [name, ms] : stages)
    if (ms >= 0.5) row("  " + name, ms);
  char note[160];
  std::printf("\nthe take\n");
  row("binding the target (first frame, once)", bind_ms);
  std::snprintf(note, sizeof note, "%.2f frames/s", 1e3 / wall_ms);
  row("frame: wall, steady state", wall_ms, note);
  row("frame: device busy", device_busy_ms);
  std::snprintf(note, sizeof note, "(%s)", cpu_device ? "host and device: a CPU device" : "host");
  row("frame: CPU time of the process", cpu_ms, note);
  std::snprintf(note, sizeof note, "x %.2f of (host + device busy) / %d cores (target 1.15)",
                wall_ms / explained, cores);
  row("frame: wall against the busy time", wall_ms, note);
  if (job.map_size <= 1024) {
    std::snprintf(note, sizeof note, "target 200 ms at 1024: %s by %.2fx",
                  wall_ms <= 200 ? "met" : "missed", wall_ms / 200);
    row("frame: wall against the 1024 target", wall_ms, note);
  }
  std::printf("whole run %.1f s (frames %.1f s)\n", total_s, r.frames_seconds);
  return 0;
} catch (const furrow::Error& e) {
  std::fprintf(stderr, "furrow_bench_take: %s\n", e.what());
  return int(e.code());
}
