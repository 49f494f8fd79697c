// A take's figures read back from its trace (furrow_bench_take, furrow_bench_pipeline): per
// steady-state frame (every frame after the first, which binds the target) the wall time, each
// stage's time (the frame's compute and its parts, the writing, the device's kernels) and how
// much of the machine the frames kept busy: wall per frame against (host busy + device busy) /
// cores, the process's CPU time standing for both on a CPU device (whose work runs on the host's
// cores).
#pragma once

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "furrow/graph/trace.hpp"

namespace furrow::bench {

inline double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The process's resident memory (/proc/self/status: VmRSS, and VmHWM, its peak since the last
// reset_peak_rss()) in MB; 0 where the kernel does not say. The maps' own count (map::MapMemory)
// leaves out the device's buffers, which on a CPU device are host memory too: this does not.
inline double status_mb(const char* field) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  double kb = 0;
  const std::size_t n = std::strlen(field);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, field, n) == 0 && line[n] == ':') kb = std::atof(line + n + 1);
  std::fclose(f);
  return kb / 1024.0 * 1.048576;  // kB (KiB) to MB
}
inline double rss_mb() {
  return status_mb("VmRSS");
}
inline double peak_rss_mb() {
  return status_mb("VmHWM");
}
// Starts VmHWM afresh from the current RSS (Linux 4.0 and later: clear_refs 5).
inline void reset_peak_rss() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

// The process's CPU time at each frame written: call mark() from the progress callback.
class FrameMarks {
 public:
  void mark() {
    const double now = cpu_seconds();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_cpu.push_back(now);
  }
  // CPU milliseconds per frame between the first frame written and the last.
  double cpu_ms_per_frame() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_cpu.size() < 2) return 0;
    return (m_cpu.back() - m_cpu.front()) * 1e3 / double(m_cpu.size() - 1);
  }

 private:
  mutable std::mutex m_mutex;
  std::vector<double> m_cpu;
};

// A printed (and JSON) row: name, milliseconds, a note.
using Row = std::function<void(const std::string&, double, const std::string&)>;

struct TakeFigures {
  double wall_ms = 0, device_busy_ms = 0, cpu_ms = 0, bind_ms = 0;
  double busy_ratio = 0;  // wall / ((host + device busy) / cores)
};

// `frames`: how many the take wrote (3 or more); `target_ms`: a frame's wall-time target, 0 for
// none.
inline TakeFigures report_take(const std::vector<graph::TraceEvent>& trace, std::size_t frames,
                               const FrameMarks& marks, bool cpu_device, int cores, const Row& row,
                               double target_ms = 0, const std::string& target_label = "") {
  static const std::regex digits("[0-9]+");
  TakeFigures f;
  double first_end = 1e300, last_end = 0;
  for (const auto& e : trace) {
    if (e.name.rfind("write frame ", 0) == 0) {
      first_end = std::min(first_end, e.end_us);
      last_end = std::max(last_end, e.end_us);
    }
    if (e.name == "bind the target") f.bind_ms += (e.end_us - e.start_us) / 1e3;
  }
  const double steady = double(frames - 1);
  f.wall_ms = (last_end - first_end) / 1e3 / steady;
  std::map<std::string, double> stage_ms;  // per frame, inside the window
  for (const auto& e : trace) {
    const double in =
        std::max(0.0, std::min(e.end_us, last_end) - std::max(e.start_us, first_end)) / 1e3 /
        steady;
    if (in <= 0) continue;
    const bool on_device = e.track.rfind("device", 0) == 0;
    if (on_device) f.device_busy_ms += in;
    stage_ms[(on_device ? "device: " : "") + std::regex_replace(e.name, digits, "N")] += in;
  }
  f.cpu_ms = marks.cpu_ms_per_frame();
  // On a CPU device the device's work is CPU time already; elsewhere it adds.
  const double busy_ms = cpu_device ? f.cpu_ms : f.cpu_ms + f.device_busy_ms;
  f.busy_ratio = f.wall_ms / (busy_ms / cores);

  std::printf("\nper frame, steady state (%zu frames after the first)\n", frames - 1);
  std::vector<std::pair<std::string, double>> stages(stage_ms.begin(), stage_ms.end());
  std::sort(stages.begin(), stages.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [name, ms] : stages)
    if (ms >= 0.5) row("  " + name, ms, "");
  char note[160];
  std::printf("\nthe take\n");
  row("binding the target (first frame, once)", f.bind_ms, "");
  std::snprintf(note, sizeof note, "%.2f frames/s", 1e3 / f.wall_ms);
  row("frame: wall, steady state", f.wall_ms, note);
  row("frame: device busy", f.device_busy_ms, "");
  std::snprintf(note, sizeof note, "(%s)", cpu_device ? "host and device: a CPU device" : "host");
  row("frame: CPU time of the process", f.cpu_ms, note);
  std::snprintf(note, sizeof note, "x %.2f of (host + device busy) / %d cores (target 1.15)",
                f.busy_ratio, cores);
  row("frame: wall against the busy time", f.wall_ms, note);
  if (target_ms > 0) {
    std::snprintf(note, sizeof note, "target %.0f ms (%s): %s by %.2fx", target_ms,
                  target_label.c_str(), f.wall_ms <= target_ms ? "met" : "missed",
                  f.wall_ms / target_ms);
    row("frame: wall against its target", f.wall_ms, note);
  }
  return f;
}

}  // namespace furrow::bench
