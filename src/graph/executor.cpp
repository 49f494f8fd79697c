#include "furrow/graph/executor.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <sstream>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/graph/buffer_pool.hpp"
#include "furrow/graph/host_trace.hpp"
#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/runtime.hpp"

namespace furrow::graph {

std::size_t default_budget(const opencl::Runtime& device) {
  return std::min<std::size_t>(device.info().global_memory / 2, std::size_t(4) << 30);
}

void RunStats::wait() const {
  if (failures.empty()) return;
  const auto& f = failures.front();
  const std::string where = "task \"" + f.name + "\": ";
  try {
    std::rethrow_exception(f.error);
  } catch (const BudgetError& e) {
    throw BudgetError(where + e.what());
  } catch (const opencl::ClError& e) {
    throw opencl::ClError("task \"" + f.name + "\"", e);
  } catch (const Error& e) {
    // The same kind of error (and so the same exit code), its message naming the task.
    switch (e.code()) {
      case ExitCode::input:
        throw InputError(where + e.what());
      case ExitCode::usage:
        throw UsageError(where + e.what());
      case ExitCode::output:
        throw OutputError(where + e.what());
      case ExitCode::device:
        throw DeviceError(where + e.what());
      case ExitCode::internal:
        throw InternalError(where + e.what());
      default:
        throw Error(e.code(), where + e.what());
    }
  } catch (const cl::Error& e) {
    throw opencl::ClError("task \"" + f.name + "\"", e.what(), e.err());
  } catch (const std::exception& e) {
    throw InternalError("task \"" + f.name + "\": " + e.what());
  }
}

std::string RunStats::summary() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(0);
  out << "tasks " << tasks_done + tasks_failed + tasks_cancelled << " (" << tasks_failed
      << " failed, " << tasks_cancelled << " cancelled)";
  for (std::size_t d = 0; d < busy_ms_per_device.size(); ++d)
    out << ", device " << d << " busy " << busy_ms_per_device[d] << " ms (" << groups_per_device[d]
        << " groups)";
  out << ", host busy " << host_busy_ms << " ms, moved " << double(bytes_moved) / 1e6 << " MB";
  for (std::size_t d = 0; d < peak_device_bytes.size(); ++d)
    out << ", peak device " << d << " memory " << double(peak_device_bytes[d]) / 1e6 << " MB";
  out << ", wall " << wall_ms << " ms";
  return out.str();
}

namespace {
using Clock = std::chrono::steady_clock;
enum class State { waiting, started, done, failed, cancelled };
}  // namespace

// The executor's host worker threads, shared by every run: they live as long as the executor.
// A host task that runs a graph of its own (an op called from a band's task) blocks its worker
// until that run ends; the pool then starts another worker, so that `threads` workers stay free
// to run tasks and nested runs cannot starve one another. Workers so started are kept.
struct Executor::HostPool {
  struct Job {
    Impl* run;
    std::size_t node;
  };
  explicit HostPool(int threads) : target(threads) {}
  ~HostPool() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
    }
    cv.notify_all();
    for (auto& t : threads) t.join();
  }

  void submit(Impl* run, std::size_t node) {
    std::lock_guard<std::mutex> lock(mutex);
    queue.push_back(Job{run, node});
    grow_locked();
    cv.notify_one();
  }

  // Around a run() called from one of this pool's workers.
  void block() {
    std::lock_guard<std::mutex> lock(mutex);
    ++blocked;
    grow_locked();
  }
  void unblock() {
    std::lock_guard<std::mutex> lock(mutex);
    --blocked;
  }

  static bool is_worker_of(const HostPool* pool) { return t_pool == pool; }
  // The calling worker's index (its trace track "host worker N"); call on a worker only.
  static int worker_index() { return t_index; }

 private:
  // Starts a worker when more jobs wait than workers are idle and fewer than `target` are
  // free. Jobs against idle workers, not "any idle worker": a worker notified for one job still
  // counts as idle until it wakes, and a second job submitted meanwhile would wait for a worker
  // to finish (the take's next frame waited so for this frame's writing).
  void grow_locked() {
    if (int(queue.size()) <= idle || int(threads.size()) - blocked >= target) return;
    const int index = int(threads.size());
    threads.emplace_back([this, index] { work(index); });
  }

  void work(int index);  // after Impl, whose host tasks it runs

  static thread_local const HostPool* t_pool;
  static thread_local int t_index;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Job> queue;
  std::vector<std::thread> threads;
  const int target;
  int blocked = 0, idle = 0;
  bool stopping = false;
};

thread_local const Executor::HostPool* Executor::HostPool::t_pool = nullptr;
thread_local int Executor::HostPool::t_index = -1;

// The milliseconds the current host task spent in runs of its own (Executor::run from a
// worker): not the task's busy time.
static thread_local double t_nested_ms = 0;

// The device the current thread's runs prefer (DevicePreference); -1: none.
static thread_local int t_device_preference = -1;

DevicePreference::DevicePreference(int device) : m_previous(t_device_preference) {
  t_device_preference = std::max(0, device);
}
DevicePreference::~DevicePreference() {
  t_device_preference = m_previous;
}
int DevicePreference::current() {
  return t_device_preference;
}

struct Executor::Impl {
  static constexpr std::size_t k_admit = std::size_t(-1);  // a message: try admitting again
  struct Message {
    std::size_t node;
    bool ok;
    std::exception_ptr error;
    Clock::time_point at;
    std::size_t moved;
  };
  struct CallbackData {
    Impl* impl;
    std::size_t node;
    std::size_t moved;
  };
  struct GroupState {
    bool admitted = false;
    int device = 0;
    std::size_t remaining = 0;
    std::vector<cl::Buffer> buffers;
    std::size_t used_bytes = 0;
  };

  Executor& ex;
  const TaskGraph& g;
  RunStats stats;
  Clock::time_point t0;
  std::vector<State> state;
  std::vector<bool> doomed;
  std::vector<std::size_t> unsatisfied;
  std::vector<std::vector<char>> satisfied;  // per node, per predecessor position
  std::vector<cl::Event> events;
  std::vector<cl::Event> first_events;  // DeviceCall::first_command, where a task named one
  std::vector<double> queued_us;
  std::vector<opencl::QueueRole> roles;
  std::vector<GroupState> groups;
  std::size_t next_group = 1, round_robin = 0;
  int preferred = -1;  // DevicePreference on the thread that started the run, modulo devices
  std::size_t device_in_flight = 0, host_running = 0, groups_in_flight = 0;
  std::size_t finished = 0;
  std::deque<std::size_t> ready;

  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Message> messages;
  std::vector<std::unique_ptr<CallbackData>> callbacks;

  Impl(Executor& e, const TaskGraph& graph) : ex(e), g(graph), t0(e.m_t0) {
    const std::size_t n = g.size();
    state.assign(n, State::waiting);
    doomed.assign(n, false);
    unsatisfied.resize(n);
    satisfied.resize(n);
    events.resize(n);
    first_events.resize(n);
    queued_us.assign(n, 0.0);
    roles.assign(n, opencl::QueueRole::compute);
    groups.resize(g.groups().size());
    for (std::size_t i = 0; i < n; ++i) {
      unsatisfied[i] = g.nodes()[i].predecessors.size();
      satisfied[i].assign(g.nodes()[i].predecessors.size(), 0);
      ++groups[g.nodes()[i].group.index].remaining;
    }
    groups[0].admitted = true;
    const std::size_t devices = ex.m_devices.size();
    if (t_device_preference >= 0) preferred = int(std::size_t(t_device_preference) % devices);
    {
      std::lock_guard<std::mutex> lock(ex.m_admission);
      ex.m_runs.push_back(this);
    }
    stats.groups_per_device.assign(devices, 0);
    stats.busy_ms_per_device.assign(devices, 0.0);
  }

  // run() returns only once every task's message has arrived, and no worker or OpenCL callback
  // touches a run after posting its last message (post notifies under the lock).
  ~Impl() {
    std::lock_guard<std::mutex> lock(ex.m_admission);
    ex.m_runs.erase(std::find(ex.m_runs.begin(), ex.m_runs.end(), this));
  }

  double now_us(Clock::time_point t) const {
    return std::chrono::duration<double, std::micro>(t - t0).count();
  }

  // A host task, on worker `index` of the executor's pool.
  void run_host(std::size_t node, int index) {
    const auto start = Clock::now();
    Message m{node, true, nullptr, {}, 0};
    t_nested_ms = 0;
    // The runs this task starts prefer what its own run prefers.
    const int worker_preference = t_device_preference;
    t_device_preference = preferred;
    try {
      g.nodes()[node].host_fn();
    } catch (...) {
      m.ok = false;
      m.error = std::current_exception();
    }
    t_device_preference = worker_preference;
    m.at = Clock::now();
    // The time it waited in graphs of its own is theirs (their host tasks count themselves).
    const double busy =
        std::chrono::duration<double, std::milli>(m.at - start).count() - t_nested_ms;
    std::lock_guard<std::mutex> lock(mutex);
    stats.host_busy_ms += std::max(0.0, busy);
    if (ex.m_options.trace)
      stats.trace.push_back(TraceEvent{g.nodes()[node].name, "host worker " + std::to_string(index),
                                       queued_us[node], now_us(start), now_us(m.at), 0,
                                       m.ok ? "done" : "failed"});
    post_locked(std::move(m));
  }

  void post(Message m) {
    std::lock_guard<std::mutex> lock(mutex);
    post_locked(std::move(m));
  }

  // Notified under the lock: once it is released the run may finish and be destroyed.
  void post_locked(Message m) {
    messages.push_back(std::move(m));
    cv.notify_one();
  }

  static void CL_CALLBACK on_complete(cl_event, cl_int status, void* data) {
    auto* d = static_cast<CallbackData*>(data);
    Message m{d->node, status == CL_COMPLETE, nullptr, Clock::now(), d->moved};
    if (!m.ok)
      m.error = std::make_exception_ptr(opencl::ClError(
          "graph::Executor", "the command of task " + d->impl->g.nodes()[d->node].name, status));
    d->impl->post(std::move(m));
  }

  // Admits groups in creation order while they fit; a group larger than every budget fails.
  void admit() {
    std::lock_guard<std::mutex> lock(ex.m_admission);
    auto& bytes_in_flight = ex.m_in_flight;
    const auto& gs = g.groups();
    while (next_group < gs.size()) {
      const std::size_t gi = next_group;
      if (groups[gi].remaining == 0) {
        ++next_group;
        continue;
      }
      const std::size_t bytes = gs[gi].bytes;
      bool fits_anywhere = false;
      int best = -1;
      const auto pinned = std::size_t(preferred);
      if (preferred >= 0 && bytes <= ex.m_pools[pinned]->budget()) {
        fits_anywhere = true;
        if (bytes_in_flight[pinned] + bytes <= ex.m_pools[pinned]->budget()) best = preferred;
      } else {
        for (std::size_t k = 0; k < ex.m_devices.size(); ++k) {
          const std::size_t d = (round_robin + k) % ex.m_devices.size();
          if (bytes <= ex.m_pools[d]->budget()) fits_anywhere = true;
          if (bytes_in_flight[d] + bytes <= ex.m_pools[d]->budget() &&
              (best < 0 || bytes_in_flight[d] < bytes_in_flight[std::size_t(best)]))
            best = int(d);
        }
      }
      if (fits_anywhere && best < 0) return;  // backpressure: wait for a group to finish
      groups[gi].admitted = true;
      ++next_group;
      if (!fits_anywhere) {
        groups[gi].device = -1;  // admitted so that its tasks fail clearly instead of stalling
      } else {
        groups[gi].device = best;
        bytes_in_flight[std::size_t(best)] += bytes;
        ++stats.groups_per_device[std::size_t(best)];
        round_robin = std::size_t(best) + 1;
        ++groups_in_flight;
        stats.max_groups_in_flight = std::max(stats.max_groups_in_flight, groups_in_flight);
      }
      // Tasks of the group that were only waiting for admission.
      for (std::size_t i = 0; i < g.size(); ++i)
        if (g.nodes()[i].group.index == gi && state[i] == State::waiting && unsatisfied[i] == 0)
          ready.push_back(i);
    }
  }

  int device_of(std::size_t node) const {
    const auto& gr = groups[g.nodes()[node].group.index];
    return g.nodes()[node].group.index == 0 ? std::max(0, preferred) : gr.device;
  }

  void satisfy(std::size_t pred, std::size_t succ) {
    const auto& preds = g.nodes()[succ].predecessors;
    for (std::size_t k = 0; k < preds.size(); ++k)
      if (preds[k] == pred && !satisfied[succ][k]) {
        satisfied[succ][k] = 1;
        if (--unsatisfied[succ] == 0 && state[succ] == State::waiting &&
            groups[g.nodes()[succ].group.index].admitted)
          ready.push_back(succ);
      }
  }

  void finish_node(std::size_t node) {
    ++finished;
    auto& gr = groups[g.nodes()[node].group.index];
    if (--gr.remaining == 0 && g.nodes()[node].group.index != 0 && gr.device >= 0) {
      auto& pool = *ex.m_pools[std::size_t(gr.device)];
      if (const auto& done = g.groups()[g.nodes()[node].group.index].on_done) done();
      for (auto& b : gr.buffers) pool.release(b, b.getInfo<CL_MEM_SIZE>());
      gr.buffers.clear();
      {
        std::lock_guard<std::mutex> lock(ex.m_admission);
        ex.m_in_flight[std::size_t(gr.device)] -= g.groups()[g.nodes()[node].group.index].bytes;
        for (Impl* other : ex.m_runs)  // memory freed: other runs may admit now
          if (other != this) other->post(Message{k_admit, true, nullptr, Clock::now(), 0});
      }
      --groups_in_flight;
      admit();
    }
  }

  void cancel_dependents(std::size_t node) {
    std::vector<std::size_t> stack(g.nodes()[node].successors);
    while (!stack.empty()) {
      const std::size_t s = stack.back();
      stack.pop_back();
      if (state[s] == State::waiting) {
        state[s] = State::cancelled;
        ++stats.tasks_cancelled;
        finish_node(s);
      } else if (state[s] == State::started) {
        doomed[s] = true;
      } else {
        continue;
      }
      for (auto t : g.nodes()[s].successors) stack.push_back(t);
    }
  }

  void fail(std::size_t node, std::exception_ptr error) {
    state[node] = State::failed;
    ++stats.tasks_failed;
    stats.failures.push_back(TaskFailure{node, g.nodes()[node].name, error});
    finish_node(node);
    cancel_dependents(node);
  }

  void start(std::size_t node) {
    const auto& n = g.nodes()[node];
    if (ex.m_options.cancel && ex.m_options.cancel->cancelled() && g.cancellable()) {
      stats.cancelled = true;
      state[node] = State::cancelled;
      ++stats.tasks_cancelled;
      finish_node(node);
      cancel_dependents(node);
      return;
    }
    queued_us[node] = now_us(Clock::now());
    if (n.kind == TaskGraph::Kind::host) {
      state[node] = State::started;
      ++host_running;
      stats.max_host_tasks_running = std::max(stats.max_host_tasks_running, host_running);
      ex.m_host_pool->submit(this, node);
      return;
    }
    const int device = device_of(node);
    auto& gr = groups[n.group.index];
    if (device < 0) {
      fail(node, std::make_exception_ptr(BudgetError(
                     "graph::Executor: group \"" + g.groups()[n.group.index].name + "\" needs " +
                     std::to_string(g.groups()[n.group.index].bytes) +
                     " bytes of device memory, more than the budget of every device; raise "
                     "--memory-budget or use smaller tiles")));
      return;
    }
    std::vector<cl::Event> wait;
    for (auto p : n.predecessors)
      if (g.nodes()[p].kind == TaskGraph::Kind::device && device_of(p) == device &&
          (state[p] == State::started || state[p] == State::done) && events[p]() != nullptr)
        wait.push_back(events[p]);
    auto& rt = *ex.m_devices[std::size_t(device)];
    DeviceCall call(rt, device, wait, *ex.m_pools[std::size_t(device)], gr.buffers, gr.used_bytes,
                    g.groups()[n.group.index].bytes);
    try {
      events[node] = n.device_fn(call);
      first_events[node] = call.first();
      roles[node] = call.role();
      rt.flush();
    } catch (...) {
      fail(node, std::current_exception());
      return;
    }
    state[node] = State::started;
    ++device_in_flight;
    stats.max_device_tasks_in_flight = std::max(stats.max_device_tasks_in_flight, device_in_flight);
    stats.bytes_moved += call.moved_bytes();
    callbacks.push_back(
        std::make_unique<CallbackData>(CallbackData{this, node, call.moved_bytes()}));
    events[node].setCallback(CL_COMPLETE, &Impl::on_complete, callbacks.back().get());
    // Successors on the same device may go as soon as this command is enqueued.
    for (auto s : n.successors)
      if (g.nodes()[s].kind == TaskGraph::Kind::device &&
          groups[g.nodes()[s].group.index].admitted && device_of(s) == device)
        satisfy(node, s);
  }

  std::string queue_name(std::size_t node) const {
    const auto r = roles[node];
    return r == opencl::QueueRole::upload     ? "upload"
           : r == opencl::QueueRole::download ? "download"
                                              : "compute";
  }

  void complete(const Message& m) {
    const auto& n = g.nodes()[m.node];
    if (n.kind == TaskGraph::Kind::host) {
      --host_running;
    } else {
      --device_in_flight;
      try {
        const cl::Event& first = first_events[m.node]() ? first_events[m.node] : events[m.node];
        const auto s = first.getProfilingInfo<CL_PROFILING_COMMAND_START>();
        const auto e = events[m.node].getProfilingInfo<CL_PROFILING_COMMAND_END>();
        const double ms = double(e - s) / 1e6;
        stats.busy_ms_per_device[std::size_t(device_of(m.node))] += ms;
        std::lock_guard<std::mutex> lock(mutex);  // workers append host events too
        if (ex.m_options.trace)
          stats.trace.push_back(TraceEvent{
              n.name, "device " + std::to_string(device_of(m.node)) + " " + queue_name(m.node),
              queued_us[m.node], now_us(m.at) - ms * 1e3, now_us(m.at), m.moved,
              m.ok ? "done" : "failed"});
      } catch (const cl::Error&) {
        // A failed command may have no profiling data.
      }
    }
    if (doomed[m.node]) {
      state[m.node] = State::cancelled;
      ++stats.tasks_cancelled;
      finish_node(m.node);
      return;
    }
    if (!m.ok) {
      fail(m.node, m.error);
      return;
    }
    state[m.node] = State::done;
    ++stats.tasks_done;
    finish_node(m.node);
    for (auto s : n.successors) satisfy(m.node, s);
  }

  RunStats run() {
    for (std::size_t i = 0; i < g.size(); ++i)
      if (unsatisfied[i] == 0 && g.nodes()[i].group.index == 0) ready.push_back(i);
    admit();
    while (finished < g.size()) {
      while (!ready.empty()) {
        const std::size_t node = ready.front();
        ready.pop_front();
        if (state[node] == State::waiting) start(node);
      }
      if (finished == g.size()) break;
      bool others;  // taken before `mutex`: the lock order is m_admission, then a run's mutex
      {
        std::lock_guard<std::mutex> admission(ex.m_admission);
        others = ex.m_runs.size() > 1;
      }
      std::unique_lock<std::mutex> lock(mutex);
      if (device_in_flight + host_running == 0 && messages.empty() && !others) {
        lock.unlock();
        throw InternalError("graph::Executor::run(): the graph stalled with " +
                            std::to_string(g.size() - finished) +
                            " tasks left (an edge into a group that the budget cannot admit "
                            "before an earlier one?)");
      }
      cv.wait(lock, [&] { return !messages.empty(); });
      std::deque<Message> batch;
      batch.swap(messages);
      lock.unlock();
      for (const auto& m : batch) {
        if (m.node == k_admit)
          admit();
        else
          complete(m);
      }
    }
    for (const auto& pool : ex.m_pools) stats.peak_device_bytes.push_back(pool->peak_allocated());
    stats.wall_ms = now_us(Clock::now()) / 1e3;
    std::lock_guard<std::mutex> lock(mutex);
    return stats;
  }
};

void Executor::HostPool::work(int index) {
  t_pool = this;
  t_index = index;
  std::unique_lock<std::mutex> lock(mutex);
  for (;;) {
    ++idle;
    cv.wait(lock, [&] { return stopping || !queue.empty(); });
    --idle;
    if (queue.empty()) return;  // stopping
    const Job job = queue.front();
    queue.pop_front();
    lock.unlock();
    job.run->run_host(job.node, index);
    lock.lock();
  }
}

Executor::Executor(std::vector<opencl::Runtime*> devices, ExecutorOptions options)
    : m_devices(std::move(devices)),
      m_options(options),
      m_t0(Clock::now()),
      m_host_threads{std::this_thread::get_id()} {
  if (m_devices.empty()) throw InternalError("graph::Executor(): no device");
  m_host_pool = std::make_unique<HostPool>(
      options.threads > 0 ? options.threads
                          : int(std::max(1u, std::thread::hardware_concurrency())));
  m_in_flight.assign(m_devices.size(), 0);
  for (auto* d : m_devices)
    m_pools.push_back(std::make_unique<BufferPool>(
        d->context(), options.memory_budget ? options.memory_budget : default_budget(*d)));
}

Executor::~Executor() = default;

std::size_t Executor::budget(std::size_t device) const {
  return m_pools.at(device)->budget();
}

void Executor::record_host(const std::string& name, Clock::time_point start, Clock::time_point end,
                           bool busy, bool failed) noexcept {
  try {
    std::lock_guard<std::mutex> lock(m_admission);
    // Inside a host task the task's own time counts already.
    const bool in_task = HostPool::is_worker_of(m_host_pool.get());
    if (busy && !in_task)
      m_totals.host_busy_ms += std::chrono::duration<double, std::milli>(end - start).count();
    if (!m_options.trace) return;
    const auto us = [&](Clock::time_point t) {
      return std::chrono::duration<double, std::micro>(t - m_t0).count();
    };
    std::string track;
    if (in_task) {
      // Inside a host task: on its worker's track, nested under the task.
      track = "host worker " + std::to_string(HostPool::worker_index());
    } else {
      track = host_thread_track(m_host_threads);
    }
    m_totals.trace.push_back(
        TraceEvent{name, track, us(start), us(start), us(end), 0, failed ? "failed" : "done"});
  } catch (...) {
    // A span that cannot be recorded (out of memory) is left out of the trace.
  }
}

RunStats Executor::run(const TaskGraph& graph) {
  // A run from inside a host task holds its worker until it ends (HostPool).
  struct Blocking {
    HostPool* pool;
    explicit Blocking(HostPool* p) : pool(HostPool::is_worker_of(p) ? p : nullptr) {
      if (pool) pool->block();
    }
    ~Blocking() {
      if (pool) pool->unblock();
    }
  } blocking(m_host_pool.get());
  RunStats s;
  const auto started = Clock::now();
  {
    Impl impl(*this, graph);
    s = impl.run();
  }
  if (blocking.pool)
    t_nested_ms += std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  std::lock_guard<std::mutex> lock(m_admission);
  auto& t = m_totals;
  t.tasks_done += s.tasks_done;
  t.tasks_failed += s.tasks_failed;
  t.tasks_cancelled += s.tasks_cancelled;
  t.cancelled = t.cancelled || s.cancelled;
  t.max_device_tasks_in_flight =
      std::max(t.max_device_tasks_in_flight, s.max_device_tasks_in_flight);
  t.max_groups_in_flight = std::max(t.max_groups_in_flight, s.max_groups_in_flight);
  t.max_host_tasks_running = std::max(t.max_host_tasks_running, s.max_host_tasks_running);
  t.groups_per_device.resize(s.groups_per_device.size());
  t.busy_ms_per_device.resize(s.busy_ms_per_device.size());
  for (std::size_t d = 0; d < s.groups_per_device.size(); ++d) {
    t.groups_per_device[d] += s.groups_per_device[d];
    t.busy_ms_per_device[d] += s.busy_ms_per_device[d];
  }
  t.peak_device_bytes = s.peak_device_bytes;  // the pools live as long as the executor
  t.bytes_moved += s.bytes_moved;
  t.host_busy_ms += s.host_busy_ms;
  t.wall_ms = s.wall_ms;  // one clock since construction
  t.failures.insert(t.failures.end(), s.failures.begin(), s.failures.end());
  t.trace.insert(t.trace.end(), s.trace.begin(), s.trace.end());
  return s;
}

}  // namespace furrow::graph
