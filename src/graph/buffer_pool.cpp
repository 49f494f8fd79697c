#include "furrow/graph/buffer_pool.hpp"

#include <algorithm>

#include "furrow/error.hpp"
#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/fault_injection.hpp"

namespace furrow::graph {

BufferPool::BufferPool(cl::Context context, std::size_t budget_bytes)
    : m_context(std::move(context)), m_budget(budget_bytes), m_keep_idle(budget_bytes / 4) {}

void BufferPool::drop(std::multimap<std::size_t, Free>::iterator it) {
  m_allocated -= it->first;
  m_idle -= it->first;
  m_free.erase(it);
}

cl::Buffer BufferPool::acquire(std::size_t bytes) {
  std::lock_guard<std::mutex> lock(m_mutex);
  if (auto it = m_free.find(bytes); it != m_free.end()) {
    cl::Buffer b = it->second.buffer;
    m_idle -= bytes;
    m_free.erase(it);
    return b;
  }
  // Make room by dropping free buffers of other sizes.
  while (m_allocated + bytes > m_budget && !m_free.empty()) drop(std::prev(m_free.end()));
  if (m_allocated + bytes > m_budget)
    throw InternalError("graph::BufferPool::acquire(): " + std::to_string(bytes) +
                        " bytes would pass the budget of " + std::to_string(m_budget) +
                        " bytes with " + std::to_string(m_allocated) + " in use");
  cl::Buffer b;
  opencl::fault_point(opencl::FaultSite::allocation, "graph::BufferPool::acquire()",
                      "clCreateBuffer");
  try {
    b = cl::Buffer(m_context, CL_MEM_READ_WRITE, bytes);
  } catch (const cl::Error& e) {
    opencl::rethrow(e, "graph::BufferPool::acquire()");
  }
  m_allocated += bytes;
  m_peak = std::max(m_peak, m_allocated);
  ++m_allocations;
  return b;
}

void BufferPool::release(const cl::Buffer& buffer, std::size_t bytes) {
  std::lock_guard<std::mutex> lock(m_mutex);
  m_free.emplace(bytes, Free{buffer, ++m_releases});
  m_idle += bytes;
  // Past the idle cap (this one kept): the buffers idle longest go.
  while (m_idle > m_keep_idle && m_free.size() > 1) {
    auto oldest = m_free.begin();
    for (auto it = m_free.begin(); it != m_free.end(); ++it)
      if (it->second.released < oldest->second.released) oldest = it;
    drop(oldest);
  }
}

std::size_t BufferPool::allocated() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_allocated;
}
std::size_t BufferPool::peak_allocated() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_peak;
}
std::size_t BufferPool::idle() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_idle;
}
std::size_t BufferPool::allocations() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_allocations;
}

}  // namespace furrow::graph
