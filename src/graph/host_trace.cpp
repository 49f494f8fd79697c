#include "furrow/graph/host_trace.hpp"

#include <algorithm>

namespace furrow::graph {

std::string host_thread_track(std::vector<std::thread::id>& threads) {
  const auto id = std::this_thread::get_id();
  auto it = std::find(threads.begin(), threads.end(), id);
  if (it == threads.end()) it = threads.insert(threads.end(), id);
  const std::size_t index = std::size_t(it - threads.begin());
  return index == 0 ? "host main" : "host thread " + std::to_string(index);
}

HostTrace::HostTrace()
    : m_t0(std::chrono::steady_clock::now()), m_threads{std::this_thread::get_id()} {}

void HostTrace::record_host(const std::string& name, std::chrono::steady_clock::time_point start,
                            std::chrono::steady_clock::time_point end, bool busy,
                            bool failed) noexcept {
  try {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (busy) m_busy_ms += std::chrono::duration<double, std::milli>(end - start).count();
    const auto us = [&](std::chrono::steady_clock::time_point t) {
      return std::chrono::duration<double, std::micro>(t - m_t0).count();
    };
    m_events.push_back(TraceEvent{name, host_thread_track(m_threads), us(start), us(start), us(end),
                                  0, failed ? "failed" : "done"});
  } catch (...) {
    // A span that cannot be recorded (out of memory) is left out of the trace.
  }
}

std::vector<TraceEvent> HostTrace::events() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_events;
}

double HostTrace::host_busy_ms() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_busy_ms;
}

}  // namespace furrow::graph
