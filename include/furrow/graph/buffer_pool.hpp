// Device buffers under a budget: buffers are reused by size; free buffers of other sizes are
// released when a new one would not fit. The executor admits groups only while their declared
// bytes fit, so acquire() never has to wait; it throws InternalError when asked past the
// budget (a group that used more than it declared).
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <vector>

#include "furrow/opencl/opencl.hpp"

namespace furrow::graph {

class BufferPool {
 public:
  BufferPool(cl::Context context, std::size_t budget_bytes);
  cl::Buffer acquire(std::size_t bytes);
  void release(const cl::Buffer& buffer, std::size_t bytes);

  std::size_t budget() const { return m_budget; }
  std::size_t allocated() const;       // bytes of every live buffer, in use or free
  std::size_t peak_allocated() const;  // the most allocated() ever was
  std::size_t allocations() const;     // buffers created (reuse keeps this low)

 private:
  cl::Context m_context;
  std::size_t m_budget;
  mutable std::mutex m_mutex;
  std::multimap<std::size_t, cl::Buffer> m_free;
  std::size_t m_allocated = 0, m_peak = 0, m_allocations = 0;
};

}  // namespace furrow::graph
