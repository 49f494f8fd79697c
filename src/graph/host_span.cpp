#include "furrow/graph/host_span.hpp"

#include "furrow/graph/executor.hpp"

namespace furrow::graph {

HostSpan::HostSpan(Executor& executor, std::string name, Kind kind)
    : m_executor(executor),
      m_name(std::move(name)),
      m_kind(kind),
      m_start(std::chrono::steady_clock::now()),
      m_exceptions(std::uncaught_exceptions()) {}

HostSpan::~HostSpan() {
  m_executor.record_host(m_name, m_start, std::chrono::steady_clock::now(), m_kind == Kind::work,
                         std::uncaught_exceptions() > m_exceptions);
}

}  // namespace furrow::graph
