// Where an op runs: a graph executor (its devices, memory budget, buffer pools, trace), or,
// for convenience in tests and small tools, one runtime (a one-device executor made for the
// call, whose buffers are not reused across calls). Pipelines pass one executor to every op.
#pragma once

#include <memory>

#include "furrow/graph/executor.hpp"
#include "furrow/opencl/runtime.hpp"

namespace furrow::ops {

class Target {
 public:
  Target(graph::Executor& executor) : m_executor(&executor) {}  // NOLINT: implicit by design
  Target(opencl::Runtime& runtime)                              // NOLINT: implicit by design
      : m_owned(std::make_shared<graph::Executor>(std::vector<opencl::Runtime*>{&runtime})),
        m_executor(m_owned.get()) {}

  graph::Executor& executor() const { return *m_executor; }
  // The first device: where shared programs are looked up before a graph runs.
  opencl::Runtime& first_device() const { return *m_executor->devices().front(); }

  // Runs `graph` (its statistics go into the executor's totals) and rethrows the first error.
  void run(const graph::TaskGraph& graph) const;

 private:
  std::shared_ptr<graph::Executor> m_owned;
  graph::Executor* m_executor;
};

}  // namespace furrow::ops
