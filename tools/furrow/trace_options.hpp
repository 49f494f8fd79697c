// --trace and --trace-picture: what a command writes of where its time went. Device commands
// get them through DeviceOptions (their executor's trace); commands that run no device work
// (`bake`, `correspond`) through HostTraceOptions, a trace of their host stages.
#pragma once

#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "furrow/graph/host_trace.hpp"
#include "furrow/graph/trace.hpp"

namespace furrow::tools {

// Adds --trace FILE and --trace-picture FILE.png, bound to `trace` and `picture`.
void add_trace_options(boost::program_options::options_description& options, std::string& trace,
                       std::string& picture);

// Writes `events` as asked (either may be empty: not asked) and says so on stderr.
void write_traces(const std::string& trace, const std::string& picture,
                  const std::vector<graph::TraceEvent>& events);

struct HostTraceOptions {
  std::string trace, picture;
  void add_to(boost::program_options::options_description& options) {
    add_trace_options(options, trace, picture);
  }
  graph::HostTrace& recorder() { return m_trace; }
  void finish() const { write_traces(trace, picture, m_trace.events()); }

 private:
  graph::HostTrace m_trace;
};

}  // namespace furrow::tools
