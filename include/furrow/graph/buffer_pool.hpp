// Device buffers under a budget: buffers are reused by size; free buffers of other sizes are
// released when a new one would not fit. The executor admits groups only while their declared
// bytes fit, so acquire() never has to wait; it throws InternalError when asked past the
// budget (a group that used more than it declared).
//
// Free buffers are kept for reuse up to a quarter of the budget, the longest idle released
// first: a run asks for many sizes (bands of each halo, channel count and map), and keeping
// every one until the budget was reached held the whole budget idle, which on a CPU device is
// the host's memory (at 4096, 2.2 GB of a take's 6.4 GB resident set; at 8192 it pushed the
// setup past 24 GB). The sizes a loop asks for again (the frames' chains) stay.
#pragma once

#include <cstddef>
#include <cstdint>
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
  std::size_t idle() const;            // bytes of the free buffers kept for reuse

 private:
  struct Free {
    cl::Buffer buffer;
    std::uint64_t released = 0;  // when, in releases: the smallest has been idle longest
  };
  void drop(std::multimap<std::size_t, Free>::iterator it);

  cl::Context m_context;
  std::size_t m_budget, m_keep_idle;
  mutable std::mutex m_mutex;
  std::multimap<std::size_t, Free> m_free;
  std::size_t m_allocated = 0, m_peak = 0, m_allocations = 0, m_idle = 0;
  std::uint64_t m_releases = 0;
};

}  // namespace furrow::graph
