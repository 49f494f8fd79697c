#include "schedule_options.hpp"

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/graph/trace.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/map.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "furrow/pipeline/trace_picture.hpp"
#include "progress.hpp"
#include "results.hpp"
#include "stop_signals.hpp"
#include "trace_options.hpp"

#include <nlohmann/json.hpp>

namespace furrow::tools {
namespace po = boost::program_options;

void DeviceOptions::add_to(po::options_description& options) {
  add_trace_options(options, trace, trace_picture);
  options.add_options()  //
      ("device,d", po::value(&device),
       "OpenCL device: index, cpu, gpu or a name substring; or several of one kind, as 0,1 or "
       "all (frames are spread over them)")  //
      ("memory-budget", po::value(&memory_budget_mb),
       "device memory for buffers, MB (default: half the device's, at most 4096)")  //
      ("threads", po::value(&threads),
       "threads for PoCL, OpenEXR and host tasks (default: cores)")  //
      ("summary", po::bool_switch(&summary),
       "print a summary of the run on stderr (with --json: also in the JSON)")  //
      ("json", po::bool_switch(&json),
       "print one JSON document on stdout: the outputs and the run's summary (docs/cli.md)")  //
      ("storage", po::value(&storage),
       "numerics: map storage precision, float or half (default: the device's profile, else "
       "float)")  //
      ("blur", po::value(&blur),
       "numerics: blur algorithm: direct, box5 (README: its bound) or auto, box5 above sigma 16 "
       "(default: the device's profile, else auto)")  //
      ("tile-size", po::value(&tile_size),
       "schedule: tile size in texels (default: the device's profile, else 2048)")  //
      ("work-group", po::value(&work_group_size),
       "schedule: work-group size, 0 the driver's choice (default: the profile's, else 64)")  //
      ("texels-per-item", po::value(&texels_per_item),
       "schedule: texels per work-item, 1, 2, 4, 8 or 16 (default: the profile's, else 4)");
}

ops::Numerics DeviceOptions::numerics() const {
  if (!m_open) throw InternalError("DeviceOptions::numerics(): called before open()");
  return m_numerics;
}

const ops::Schedule& DeviceOptions::schedule() const {
  if (!m_open) throw InternalError("DeviceOptions::schedule(): called before open()");
  return m_schedule;
}

namespace {
graph::CancelToken g_cancel;
}  // namespace

void DeviceOptions::open() {
  results().use_json(json);
  // Ctrl-C or a farm's SIGTERM cancels what has not started; the command exits with code 6
  // ("cancelled") once the tasks in flight are done, leaving no half-written outputs.
  // A second signal cancels again: nothing more (tools/furrow/stop_signals.hpp).
  on_stop_signal([] { g_cancel.cancel(); });
  if (threads < 0) throw UsageError("--threads " + std::to_string(threads) + ": expected >= 0");
  // Faults on purpose (README "Faults"): a spec that cannot be read is refused before any work.
  if (const char* faults = std::getenv("FURROW_FAULTS")) opencl::set_faults(faults);
  if (memory_budget_mb < 0)
    throw UsageError("--memory-budget " + number_text(memory_budget_mb) +
                     ": expected 0 (the device's default) or more MB");
  const int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(n).c_str(), 0);
  map::set_exr_threads(n);
  // One device, or several of one kind (--device 0,1 or all): the executor places work on
  // each, a take's frames whole on one device each; the first one's profile holds for all.
  const auto all = opencl::list_devices();
  for (int index : opencl::select_devices(all, opencl::device_selector(device)))
    m_runtimes.push_back(std::make_unique<opencl::Runtime>(all.at(std::size_t(index))));
  m_runtime = m_runtimes.front().get();

  // The schedule and numerics: each option given wins, then the device's profile, then the
  // built-in defaults; the result is validated as a whole.
  m_profile = ops::load_profile(m_runtime->info());
  m_schedule = m_profile.profile.schedule;
  if (tile_size != 0) m_schedule.tile_size = tile_size;
  if (work_group_size != -1) m_schedule.work_group_size = work_group_size;
  if (texels_per_item != 0) m_schedule.texels_per_item = texels_per_item;
  ops::validate(m_schedule);
  m_numerics = m_profile.profile.numerics.value_or(ops::Numerics{});
  if (m_profile.profile.numerics && (storage.empty() || blur.empty()))
    std::cerr << "furrow: numerics from the tuning profile " << m_profile.path << ": storage "
              << map::to_string(m_numerics.storage) << ", blur " << ops::to_string(m_numerics.blur)
              << " (--storage / --blur choose others)\n";
  if (!storage.empty()) m_numerics.storage = map::parse_precision(storage);
  if (!blur.empty()) m_numerics.blur = ops::parse_blur_algorithm(blur);
  m_open = true;

  graph::ExecutorOptions o;
  o.memory_budget = std::size_t(memory_budget_mb * 1024 * 1024);
  o.threads = n;
  o.trace = !trace.empty() || !trace_picture.empty();
  o.cancel = &g_cancel;
  std::vector<opencl::Runtime*> devices;
  for (const auto& r : m_runtimes) devices.push_back(r.get());
  m_executor = std::make_unique<graph::Executor>(devices, o);
}

pipeline::JobCallbacks DeviceOptions::callbacks(const std::string& command) {
  // A line per frame where stderr is a log (a file, a farm's), the progress bar on a terminal.
  const bool terminal = isatty(fileno(stderr));
  return {stderr_log(command), stderr_progress(command), [] { return g_cancel.cancelled(); },
          terminal ? pipeline::Log() : stderr_log(command)};
}

void DeviceOptions::finish() {
  if (!m_executor) return;
  write_traces(trace, trace_picture, m_executor->totals().trace);
  const auto& t = m_executor->totals();
  if (summary)
    std::cerr << "tuning profile: " << ops::to_string(m_profile.match)
              << (m_profile.path.empty() ? "" : " (" + m_profile.path + ")") << ", tile "
              << m_schedule.tile_size << ", work-group " << m_schedule.work_group_size
              << ", texels per item " << m_schedule.texels_per_item << "\n"
              << t.summary() << ", peak host map memory " << map::MapMemory::peak_bytes() / 1000000
              << " MB\n";
  if (summary || json) {
    nlohmann::json devices = nlohmann::json::array();
    for (std::size_t d = 0; d < t.busy_ms_per_device.size(); ++d)
      devices.push_back(
          {{"busy_ms", t.busy_ms_per_device[d]},
           {"groups", d < t.groups_per_device.size() ? t.groups_per_device[d] : 0},
           {"peak_bytes", d < t.peak_device_bytes.size() ? t.peak_device_bytes[d] : 0}});
    results().set("summary", {{"tasks", t.tasks_done + t.tasks_failed + t.tasks_cancelled},
                              {"tasks_failed", t.tasks_failed},
                              {"tasks_cancelled", t.tasks_cancelled},
                              {"devices", devices},
                              {"host_busy_ms", t.host_busy_ms},
                              {"bytes_moved", t.bytes_moved},
                              {"wall_ms", t.wall_ms},
                              {"peak_host_map_bytes", map::MapMemory::peak_bytes()},
                              {"tuning_profile", ops::to_string(m_profile.match)},
                              {"profile_path", m_profile.path},
                              {"schedule",
                               {{"tile_size", m_schedule.tile_size},
                                {"work_group_size", m_schedule.work_group_size},
                                {"texels_per_item", m_schedule.texels_per_item}}},
                              {"numerics",
                               {{"storage", map::to_string(m_numerics.storage)},
                                {"blur", ops::to_string(m_numerics.blur)}}}});
  }
}

}  // namespace furrow::tools
