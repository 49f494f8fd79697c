#include "trace_options.hpp"

#include <iostream>

#include "furrow/map/image_io.hpp"
#include "furrow/pipeline/trace_picture.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void add_trace_options(po::options_description& options, std::string& trace, std::string& picture) {
  options.add_options()  //
      ("trace", po::value(&trace),
       "write a Chrome trace JSON of the run (Perfetto, chrome://tracing)")  //
      ("trace-picture", po::value(&picture),
       "write a PNG picture of the run's trace: a row per host and device track, a bar per "
       "task or stage");
}

void write_traces(const std::string& trace, const std::string& picture,
                  const std::vector<graph::TraceEvent>& events) {
  if (!trace.empty()) {
    graph::write_chrome_trace(trace, events);
    std::cerr << "trace: " << trace << "\n";
  }
  if (!picture.empty()) {
    map::write_png(picture, pipeline::trace_picture(events));
    std::cerr << "trace picture: " << picture << "\n";
  }
}

}  // namespace furrow::tools
