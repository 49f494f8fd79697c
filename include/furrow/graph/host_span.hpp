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

class Executor;

class HostSpan {
 public:
  enum class Kind { stage, work };
  HostSpan(Executor& executor, std::string name, Kind kind = Kind::stage);
  // Records the span: "done", or "failed" when an exception unwinds through it.
  ~HostSpan();
  HostSpan(const HostSpan&) = delete;
  HostSpan& operator=(const HostSpan&) = delete;

 private:
  Executor& m_executor;
  std::string m_name;
  Kind m_kind;
  std::chrono::steady_clock::time_point m_start;
  int m_exceptions;
};

// f() inside a span: `const auto m = in_span(executor, "read the target", work, [&] {...});`.
template <typename F>
auto in_span(Executor& executor, std::string name, HostSpan::Kind kind, F&& f) {
  const HostSpan span(executor, std::move(name), kind);
  return f();
}

}  // namespace furrow::graph
