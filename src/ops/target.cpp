#include "furrow/ops/target.hpp"

#include "furrow/error.hpp"

namespace furrow::ops {

void Target::run(const graph::TaskGraph& graph) const {
  const auto stats = m_executor->run(graph);
  stats.wait();
  if (stats.cancelled) throw Error(ExitCode::cancelled, "the run was cancelled");
}

}  // namespace furrow::ops
