#include "schedule_options.hpp"

#include <csignal>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/graph/trace.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/map.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void DeviceOptions::add_to(po::options_description& options) {
  options.add_options()                                                                       //
      ("device,d", po::value(&device), "OpenCL device: index, cpu, gpu or a name substring")  //
      ("memory-budget", po::value(&memory_budget_mb),
       "device memory for buffers, MB (default: half the device's, at most 4096)")  //
      ("threads", po::value(&threads),
       "threads for PoCL, OpenEXR and host tasks (default: cores)")  //
      ("trace", po::value(&trace),
       "write a Chrome trace JSON of the run (Perfetto, chrome://tracing)")      //
      ("summary", po::bool_switch(&summary), "print a summary line of the run")  //
      ("storage", po::value(&storage)->default_value(storage),
       "numerics: map storage precision, float or half")  //
      ("blur", po::value(&blur)->default_value(blur),
       "numerics: blur algorithm, direct or box5 (README: its bound)")  //
      ("tile-size", po::value(&schedule.tile_size)->default_value(schedule.tile_size),
       "schedule: tile size in texels")  //
      ("work-group", po::value(&schedule.work_group_size)->default_value(schedule.work_group_size),
       "schedule: work-group size (0: the driver's choice)")  //
      ("texels-per-item",
       po::value(&schedule.texels_per_item)->default_value(schedule.texels_per_item),
       "schedule: texels per work-item (1, 2, 4, 8, 16)");
}

ops::Numerics DeviceOptions::numerics() const {
  ops::validate(schedule);
  return ops::Numerics{map::parse_precision(storage), ops::parse_blur_algorithm(blur)};
}

namespace {
graph::CancelToken g_cancel;
extern "C" void on_signal(int) {
  g_cancel.cancel();
}  // only an atomic store: signal-safe
}  // namespace

void DeviceOptions::open() {
  // Ctrl-C or a farm's SIGTERM cancels what has not started; the command exits with code 6
  // ("cancelled") once the tasks in flight are done, leaving no half-written outputs.
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (threads < 0) throw UsageError("--threads " + std::to_string(threads) + ": expected >= 0");
  if (memory_budget_mb < 0)
    throw UsageError("--memory-budget " + std::to_string(memory_budget_mb) + ": expected >= 0");
  const int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(n).c_str(), 0);
  map::set_exr_threads(n);
  m_runtime = std::make_unique<cl::Runtime>(cl::RuntimeOptions{device, ""});
  graph::ExecutorOptions o;
  o.memory_budget = std::size_t(memory_budget_mb * 1024 * 1024);
  o.threads = n;
  o.trace = !trace.empty();
  o.cancel = &g_cancel;
  m_executor = std::make_unique<graph::Executor>(std::vector<cl::Runtime*>{m_runtime.get()}, o);
}

void DeviceOptions::finish() {
  if (!m_executor) return;
  if (!trace.empty()) {
    graph::write_chrome_trace(trace, m_executor->totals().trace);
    std::cerr << "trace: " << trace << "\n";
  }
  if (summary)
    std::cerr << m_executor->totals().summary() << ", peak host map memory "
              << map::MapMemory::peak_bytes() / 1000000 << " MB\n";
}

}  // namespace furrow::tools
