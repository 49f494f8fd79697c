// The trace of a command that runs no device work (`furrow bake`, `furrow correspond`): its host
// spans (graph::HostSpan) by stage, on one clock since construction, on a track per thread
// ("host main" for the constructing thread), in the form an Executor's trace takes, so that the
// same writers (graph::write_chrome_trace, pipeline::trace_picture) draw it.
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "furrow/graph/host_span.hpp"
#include "furrow/graph/trace.hpp"

namespace furrow::graph {

// The calling thread's track among `threads` (first use order, added when new): "host main"
// for the first, "host thread N" for the others. Not thread-safe: callers hold their lock.
std::string host_thread_track(std::vector<std::thread::id>& threads);

class HostTrace final : public HostRecorder {
 public:
  HostTrace();
  void record_host(const std::string& name, std::chrono::steady_clock::time_point start,
                   std::chrono::steady_clock::time_point end, bool busy,
                   bool failed) noexcept override;
  // What was recorded so far, in the order the spans ended.
  std::vector<TraceEvent> events() const;
  double host_busy_ms() const;

 private:
  mutable std::mutex m_mutex;
  std::chrono::steady_clock::time_point m_t0;
  std::vector<std::thread::id> m_threads;
  std::vector<TraceEvent> m_events;
  double m_busy_ms = 0;
};

}  // namespace furrow::graph
