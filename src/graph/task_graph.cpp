#include "furrow/graph/task_graph.hpp"

#include "furrow/error.hpp"
#include "furrow/graph/buffer_pool.hpp"
#include "furrow/opencl/runtime.hpp"

namespace furrow::graph {

DeviceCall::DeviceCall(opencl::Runtime& runtime, int device,
                       const std::vector<cl::Event>& wait_list, BufferPool& pool,
                       std::vector<cl::Buffer>& group_buffers, std::size_t& group_bytes,
                       std::size_t group_budget)
    : m_runtime(runtime),
      m_device(device),
      m_wait_list(wait_list),
      m_pool(pool),
      m_group_buffers(group_buffers),
      m_group_bytes(group_bytes),
      m_group_budget(group_budget) {}

cl::CommandQueue& DeviceCall::queue(opencl::QueueRole role) {
  m_role = role;
  return m_runtime.queue(role);
}

cl::Buffer DeviceCall::buffer(std::size_t bytes) {
  if (m_group_bytes + bytes > m_group_budget)
    throw InternalError("graph::DeviceCall::buffer(): the group asks for " +
                        std::to_string(m_group_bytes + bytes) + " bytes but declared " +
                        std::to_string(m_group_budget));
  cl::Buffer b = m_pool.acquire(bytes);
  m_group_bytes += bytes;
  m_group_buffers.push_back(b);
  return b;
}

Task& Task::precede(Task other) {
  m_graph->edge(m_id, other.m_id);
  return *this;
}

Task& Task::succeed(Task other) {
  m_graph->edge(other.m_id, m_id);
  return *this;
}

TaskGraph::TaskGraph() {
  m_groups.push_back(Group{"default", 0, {}});
}

GroupId TaskGraph::group(std::string name, std::size_t device_bytes) {
  m_groups.push_back(Group{std::move(name), device_bytes, {}});
  return GroupId{m_groups.size() - 1};
}

void TaskGraph::add_bytes(GroupId group, std::size_t device_bytes) {
  if (group.index == 0 || group.index >= m_groups.size())
    throw InternalError("graph::TaskGraph::add_bytes(): no group " + std::to_string(group.index) +
                        " needing device memory");
  m_groups[group.index].bytes += device_bytes;
}

void TaskGraph::on_done(GroupId group, std::function<void()> fn) {
  if (group.index == 0 || group.index >= m_groups.size())
    throw InternalError("graph::TaskGraph::on_done(): no group " + std::to_string(group.index) +
                        " needing device memory");
  m_groups[group.index].on_done = std::move(fn);
}

Task TaskGraph::device(std::string name, GroupId group, DeviceFn fn) {
  m_nodes.push_back(Node{std::move(name), Kind::device, group, std::move(fn), {}, {}, {}});
  return Task(this, m_nodes.size() - 1);
}

Task TaskGraph::host(std::string name, HostFn fn, GroupId group) {
  m_nodes.push_back(Node{std::move(name), Kind::host, group, {}, std::move(fn), {}, {}});
  return Task(this, m_nodes.size() - 1);
}

void TaskGraph::edge(std::size_t from, std::size_t to) {
  if (from >= m_nodes.size() || to >= m_nodes.size() || from == to)
    throw InternalError("graph::TaskGraph::edge(): bad edge " + std::to_string(from) + " -> " +
                        std::to_string(to));
  // Tasks are added in an order the edges respect, so the graph has no cycle by construction.
  if (from > to)
    throw InternalError("graph::TaskGraph::edge(): edge " + m_nodes[from].name + " -> " +
                        m_nodes[to].name + " points to an earlier task; add tasks in order");
  m_nodes[from].successors.push_back(to);
  m_nodes[to].predecessors.push_back(from);
}

}  // namespace furrow::graph
