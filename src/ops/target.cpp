#include "furrow/ops/target.hpp"

namespace furrow::ops {

void Target::run(const graph::TaskGraph& graph) const {
  m_executor->run(graph).wait();
}

}  // namespace furrow::ops
