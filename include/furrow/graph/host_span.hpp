// Host work outside the graphs' tasks (reading and writing files, bakes, correspondence, shape
// transfer), named by stage, in an executor's trace and summary beside the graphs' tasks: a
// Perfetto view of a run then says where its time went, not only where the device's did.
//
// A span is a complete event on its thread's "host" track (the executor's own thread: "host
// main"); spans nest, a stage's parts inside it. A `work` span (decoding, encoding, rasterizing,
// solving: no graph runs inside it) also counts into RunStats::host_busy_ms; a `stage` span,
// which waits for device work inside it, counts only in the trace.
#pragma once

#include <chrono>
#include <exception>
#include <string>

namespace furrow::graph {

// Where spans go: an Executor (beside its graphs' tasks), or a HostTrace (host_trace.hpp) for
// commands that run no device work.
class HostRecorder {
 public:
  // Host work from start to end on the calling thread: into the trace, and into the host busy
  // time when `busy`. Safe from any thread; never throws.
  virtual void record_host(const std::string& name, std::chrono::steady_clock::time_point start,
                           std::chrono::steady_clock::time_point end, bool busy,
                           bool failed) noexcept = 0;

 protected:
  ~HostRecorder() = default;
};

class HostSpan {
 public:
  enum class Kind { stage, work };
  HostSpan(HostRecorder& recorder, std::string name, Kind kind = Kind::stage);
  // Records the span: "done", or "failed" when an exception unwinds through it.
  ~HostSpan();
  HostSpan(const HostSpan&) = delete;
  HostSpan& operator=(const HostSpan&) = delete;

 private:
  HostRecorder& m_recorder;
  std::string m_name;
  Kind m_kind;
  std::chrono::steady_clock::time_point m_start;
  int m_exceptions;
};

// f() inside a span: `const auto m = in_span(executor, "read the target", work, [&] {...});`.
template <typename F>
auto in_span(HostRecorder& recorder, std::string name, HostSpan::Kind kind, F&& f) {
  const HostSpan span(recorder, std::move(name), kind);
  return f();
}

}  // namespace furrow::graph
