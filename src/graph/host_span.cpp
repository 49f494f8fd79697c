#include "furrow/graph/host_span.hpp"

namespace furrow::graph {

HostSpan::HostSpan(HostRecorder& recorder, std::string name, Kind kind)
    : m_recorder(recorder),
      m_name(std::move(name)),
      m_kind(kind),
      m_start(std::chrono::steady_clock::now()),
      m_exceptions(std::uncaught_exceptions()) {}

HostSpan::~HostSpan() {
  m_recorder.record_host(m_name, m_start, std::chrono::steady_clock::now(), m_kind == Kind::work,
                         std::uncaught_exceptions() > m_exceptions);
}

}  // namespace furrow::graph
