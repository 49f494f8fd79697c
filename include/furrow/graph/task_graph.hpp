// The task graph (docs/architecture.md "Layers", layer `graph`): device tasks (one OpenCL
// command each: an upload, a kernel, a download, on one tile) and host tasks (CPU work, file
// I/O), joined by explicit edges, read like the diagram they describe:
//
//   graph::TaskGraph g;
//   auto tile = g.group("tile 3", bytes_needed);
//   auto up = g.device("upload", tile, [&](graph::DeviceCall& c) { ... return event; });
//   auto k  = g.device("blur_h", tile, ...);
//   auto w  = g.host("write rows", [&] { ... });
//   up.precede(k);  k.precede(w);
//
// A group is what the memory budget admits as a whole (a tile and the buffers its tasks use)
// and what the placement policy puts on one device; see executor.hpp.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "furrow/opencl/opencl.hpp"
#include "furrow/opencl/runtime.hpp"

namespace furrow::graph {

class BufferPool;
class TaskGraph;

// What a device task's function gets: the device it was placed on, the wait list it must pass
// to its one enqueue call (the events of its predecessors on this device), and the group's
// buffers.
class DeviceCall {
 public:
  DeviceCall(opencl::Runtime& runtime, int device, const std::vector<cl::Event>& wait_list,
             BufferPool& pool, std::vector<cl::Buffer>& group_buffers, std::size_t& group_bytes,
             std::size_t group_budget);
  opencl::Runtime& runtime() { return m_runtime; }
  // The queue for this command's role: uploads, kernels and downloads go on separate in-order
  // queues on devices with their own memory (opencl::Runtime), so that transfers overlap compute.
  cl::CommandQueue& queue(opencl::QueueRole role = opencl::QueueRole::compute);
  opencl::QueueRole role() const { return m_role; }  // of the last queue() asked for
  int device() const { return m_device; }
  // Pass this to the enqueue call, so that the command waits for its predecessors.
  const std::vector<cl::Event>* wait_list() const {
    return m_wait_list.empty() ? nullptr : &m_wait_list;
  }
  // A buffer of `bytes` from the device's pool, the group's until the group completes. The
  // group's buffers together may not exceed the bytes the group declared.
  cl::Buffer buffer(std::size_t bytes);
  // Bytes this command moves between host and device (for the trace and the summary).
  void moved(std::size_t bytes) { m_moved += bytes; }
  std::size_t moved_bytes() const { return m_moved; }
  // A task of several commands (a gather, its padding rounds, its read-back) names its first
  // here: its device time in the trace and the busy figures then runs from that command's
  // start to the returned event's end, not the last command's alone. The first call counts.
  void first_command(const cl::Event& e) {
    if (m_first() == nullptr) m_first = e;
  }
  const cl::Event& first() const { return m_first; }

 private:
  opencl::Runtime& m_runtime;
  int m_device;
  const std::vector<cl::Event>& m_wait_list;
  BufferPool& m_pool;
  std::vector<cl::Buffer>& m_group_buffers;
  std::size_t& m_group_bytes;
  std::size_t m_group_budget;
  std::size_t m_moved = 0;
  cl::Event m_first;
  opencl::QueueRole m_role = opencl::QueueRole::compute;
};

using DeviceFn = std::function<cl::Event(DeviceCall&)>;  // enqueues one command, returns its event
using HostFn = std::function<void()>;

struct GroupId {
  std::size_t index = 0;  // 0: the default group, which needs no device memory
};

class Task {
 public:
  Task() = default;
  // This task runs before `other`.
  Task& precede(Task other);
  // This task runs after `other`.
  Task& succeed(Task other);
  std::size_t id() const { return m_id; }

 private:
  friend class TaskGraph;
  Task(TaskGraph* graph, std::size_t id) : m_graph(graph), m_id(id) {}
  TaskGraph* m_graph = nullptr;
  std::size_t m_id = 0;
};

class TaskGraph {
 public:
  enum class Kind { device, host };
  struct Node {
    std::string name;
    Kind kind;
    GroupId group;
    DeviceFn device_fn;
    HostFn host_fn;
    std::vector<std::size_t> successors, predecessors;
  };
  struct Group {
    std::string name;
    std::size_t bytes = 0;  // device memory the group's tasks need at most, together
    // Called once every task of the group has run, before its buffers go back to the pool:
    // whoever holds references to them (ops::TileChain's slots) lets go of them there. Else
    // the pool, once it drops a buffer to make room or past its idle cap, does not free it (the
    // graph still holds it), and a frame at 8192 held 12 GB of device buffers under a budget
    // of 1.5 GB.
    std::function<void()> on_done;
  };

  TaskGraph();
  // A group needing `device_bytes` of device buffers; admitted in creation order.
  GroupId group(std::string name, std::size_t device_bytes);
  // More device bytes for a group whose tasks are added one op at a time (ops::TileChain):
  // the executor reads the total when the graph runs.
  void add_bytes(GroupId group, std::size_t device_bytes);
  // Group::on_done of `group`.
  void on_done(GroupId group, std::function<void()> fn);
  Task device(std::string name, GroupId group, DeviceFn fn);
  Task host(std::string name, HostFn fn, GroupId group = {});
  void edge(std::size_t from, std::size_t to);

  // A graph that is not cancellable runs to its end whatever the executor's CancelToken says
  // (a frame's files, once their writing has begun).
  void set_cancellable(bool cancellable) { m_cancellable = cancellable; }
  bool cancellable() const { return m_cancellable; }

  const std::vector<Node>& nodes() const { return m_nodes; }
  const std::vector<Group>& groups() const { return m_groups; }
  std::size_t size() const { return m_nodes.size(); }

 private:
  std::vector<Node> m_nodes;
  std::vector<Group> m_groups;
  bool m_cancellable = true;
};

}  // namespace furrow::graph
