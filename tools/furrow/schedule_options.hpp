// The options every map-processing command shares: device, numerics and schedule.
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include <memory>

#include "furrow/cl/runtime.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/ops/op_options.hpp"

namespace furrow::tools {

// The device, its executor (memory budget, threads, trace) and the ops' numerics and schedule,
// the same on every command that runs the graph.
struct DeviceOptions {
  std::string device;
  double memory_budget_mb = 0;  // 0: graph::default_budget()
  int threads = 0;              // 0: the core count
  std::string trace;            // Chrome trace JSON to write at the end
  bool summary = false;
  std::string storage = "float";
  std::string blur = "direct";
  ops::Schedule schedule;

  void add_to(boost::program_options::options_description& options);
  ops::Numerics numerics() const;

  // Applies --threads to PoCL (POCL_MAX_PTHREAD_COUNT, unless already set) and to OpenEXR's
  // codec threads, then opens the device and its executor. Call before any other OpenCL use.
  void open();
  cl::Runtime& runtime() { return *m_runtime; }
  graph::Executor& executor() { return *m_executor; }
  // Writes the trace and prints the summary line, as asked.
  void finish();

 private:
  std::unique_ptr<cl::Runtime> m_runtime;
  std::unique_ptr<graph::Executor> m_executor;
};

}  // namespace furrow::tools
