// The options every map-processing command shares: device, numerics and schedule.
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include <memory>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/run_job.hpp"

namespace furrow::tools {

// The device, its executor (memory budget, threads, trace) and the ops' numerics and schedule,
// the same on every command that runs the graph.
struct DeviceOptions {
  std::string device;
  double memory_budget_mb = 0;  // 0: graph::default_budget()
  int threads = 0;              // 0: the core count
  std::string trace;            // Chrome trace JSON to write at the end
  std::string trace_picture;    // PNG of the trace to write at the end
  bool summary = false;
  bool json = false;  // --json: stdout is one JSON document (results.hpp)
  // Numerics and schedule as given on the command line; unset ones come from the device's
  // tuning profile (ops/tuning_profile.hpp), else the built-in defaults.
  std::string storage, blur;
  int tile_size = 0, work_group_size = -1, texels_per_item = 0;

  void add_to(boost::program_options::options_description& options);

  // Applies --threads to PoCL (POCL_MAX_PTHREAD_COUNT, unless already set) and to OpenEXR's
  // codec threads, then opens the device and its executor and loads its tuning profile. Call
  // before any other OpenCL use.
  void open();
  opencl::Runtime& runtime() { return *m_runtime; }
  graph::Executor& executor() { return *m_executor; }
  // After open(): the options given, else the profile's, else the built-in ones. A profile's
  // numerics (only `furrow tune --numerics` writes them) are announced on stderr when used.
  ops::Numerics numerics() const;
  const ops::Schedule& schedule() const;
  const ops::ProfileChoice& profile() const { return m_profile; }
  // Writes the trace and prints the summary line, as asked.
  void finish();
  // Logs and progress on stderr as "furrow COMMAND: ...", and cancellation by Ctrl-C/SIGTERM.
  static pipeline::JobCallbacks callbacks(const std::string& command);

 private:
  std::vector<std::unique_ptr<opencl::Runtime>> m_runtimes;  // the executor's devices
  opencl::Runtime* m_runtime = nullptr;                      // the first
  std::unique_ptr<graph::Executor> m_executor;
  ops::ProfileChoice m_profile;
  ops::Numerics m_numerics;
  ops::Schedule m_schedule;
  bool m_open = false;
};

}  // namespace furrow::tools
