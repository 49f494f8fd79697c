// A Chrome trace (the JSON that Perfetto and chrome://tracing open) of a graph run: one
// complete event per task with its queued, start and end times, its device and queue (or the
// host worker), and the bytes it moved.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace furrow::graph {

struct TraceEvent {
  std::string name;
  std::string track;     // "device 0 queue", "host worker 1"
  double queued_us = 0;  // host clock, microseconds since the run started
  double start_us = 0;
  double end_us = 0;
  std::size_t bytes = 0;
  std::string status;  // "done", "failed"
};

// Writes the events (through a temporary file renamed into place); throws OutputError.
void write_chrome_trace(const std::string& path, const std::vector<TraceEvent>& events);

}  // namespace furrow::graph
