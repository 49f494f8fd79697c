// Runs a TaskGraph on one or more devices. run() may be called from several threads at once
// (for instance from a host task of an enclosing graph); the memory budget holds across them.
//
// Scheduling: a task starts when its predecessors allow it. A device task waits only for the
// *enqueueing* of its predecessors on the same device (their events go into its wait list:
// no clFinish between tasks), and for the completion of every other predecessor. Host tasks
// run on the executor's pool of worker threads (ExecutorOptions::threads of them, started as
// work comes and kept until the executor ends, shared by every run), so host I/O overlaps device
// work. A host task may run a graph of its own (nesting): while it waits for that run, the pool
// keeps `threads` other workers free.
//
// Memory and placement: groups are admitted in creation order while their declared device
// bytes fit the device's budget (backpressure: later tiles wait, nothing fails). Placement
// policy: a group goes to the device with the fewest bytes in flight that can admit it, ties
// broken round robin (or the device a DevicePreference names); all tasks of a group run on its
// device. Results are the same bytes whichever device runs a tile.
//
// Errors: a task that throws (an OpenCL error, a host exception) or whose command fails is
// marked failed and everything that depends on it is cancelled; independent tasks (other
// tiles, frames, sequences) still run. run() returns when nothing more can run; wait() then
// rethrows the first error, naming its task. A CancelToken, checked between tasks, cancels
// every task not yet started: a state (RunStats::cancelled), not a crash.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/graph/task_graph.hpp"
#include "furrow/graph/trace.hpp"

namespace furrow::opencl {
class Runtime;
}

namespace furrow::graph {

// A group that needs more device memory than the budget of every device: the caller may retry
// with smaller tiles.
class BudgetError : public DeviceError {
 public:
  explicit BudgetError(const std::string& what) : DeviceError(what) {}
};

class CancelToken {
 public:
  void cancel() { m_cancelled = true; }
  bool cancelled() const { return m_cancelled; }

 private:
  std::atomic<bool> m_cancelled{false};
};

// While one lives on a thread, the runs started from that thread (and from those runs' host
// tasks) place every group on device `device` of their executor (taken modulo the device
// count), waiting for its memory rather than going elsewhere; a group larger than that
// device's budget is placed as usual. A take so puts each whole frame on one device. Nests.
class DevicePreference {
 public:
  explicit DevicePreference(int device);
  ~DevicePreference();
  DevicePreference(const DevicePreference&) = delete;
  DevicePreference& operator=(const DevicePreference&) = delete;
  static int current();  // -1: none

 private:
  int m_previous;
};

struct ExecutorOptions {
  std::size_t memory_budget = 0;  // bytes per device; 0: default_budget() of each device
  int threads = 0;                // host worker threads; 0: the core count
  bool trace = false;             // record a TraceEvent per task
  CancelToken* cancel = nullptr;
};

// Half the device's global memory, at most 4 GiB.
std::size_t default_budget(const opencl::Runtime& device);

struct TaskFailure {
  std::size_t task;
  std::string name;
  std::exception_ptr error;
};

struct RunStats {
  std::size_t tasks_done = 0, tasks_failed = 0, tasks_cancelled = 0;
  bool cancelled = false;
  std::size_t max_device_tasks_in_flight = 0;  // enqueued and not complete, all devices
  std::size_t max_groups_in_flight = 0;
  std::size_t max_host_tasks_running = 0;
  std::vector<std::size_t> groups_per_device;
  std::vector<std::size_t> peak_device_bytes;  // per device: the pool's peak allocation
  std::size_t bytes_moved = 0;
  double wall_ms = 0;
  std::vector<double> busy_ms_per_device;  // device command time from profiling
  double host_busy_ms = 0;
  std::vector<TaskFailure> failures;  // in the order they happened
  std::vector<TraceEvent> trace;

  // Rethrows the first failure's exception; its message gains the task's name.
  void wait() const;
  // "tasks 120 (0 failed, 0 cancelled), device 0 busy 812 ms, host busy 40 ms, moved 1.2 GB,
  // peak device memory 268 MB, wall 950 ms"
  std::string summary() const;
};

class Executor final : public HostRecorder {
 public:
  Executor(std::vector<opencl::Runtime*> devices, ExecutorOptions options = {});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  RunStats run(const TaskGraph& graph);
  // Everything this executor ran so far, its trace on one clock (since construction): what
  // `--trace` writes and the summary line prints.
  const RunStats& totals() const { return m_totals; }
  const std::vector<opencl::Runtime*>& devices() const { return m_devices; }
  // Host work, from start to end on the calling thread (graph::HostSpan records its spans here):
  // into the trace when tracing, on the thread's track (inside a host task, its worker's track,
  // nested under the task), and into host_busy_ms when `busy` and outside a host task (whose
  // time counts already). Safe from any thread; never throws.
  void record_host(const std::string& name, std::chrono::steady_clock::time_point start,
                   std::chrono::steady_clock::time_point end, bool busy,
                   bool failed) noexcept override;
  std::size_t budget(std::size_t device) const;

 private:
  struct Impl;
  std::vector<opencl::Runtime*> m_devices;
  ExecutorOptions m_options;
  std::vector<std::unique_ptr<BufferPool>> m_pools;
  std::chrono::steady_clock::time_point m_t0;
  RunStats m_totals;
  // Runs may go on concurrently (an op called from a host task of another graph): the budget
  // is shared, so admission is the executor's, and a run that frees memory wakes the others.
  std::mutex m_admission;
  std::vector<std::size_t> m_in_flight;  // bytes admitted per device, all runs
  std::vector<Impl*> m_runs;
  // The threads that recorded host spans, in first-use order (the executor's own thread first):
  // their tracks.
  std::vector<std::thread::id> m_host_threads;
  struct HostPool;
  std::unique_ptr<HostPool> m_host_pool;  // last: its workers stop before the rest goes
};

}  // namespace furrow::graph
