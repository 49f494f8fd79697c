#include "furrow/graph/trace.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "furrow/error.hpp"
#include "furrow/temporary_files.hpp"

namespace furrow::graph {

void write_chrome_trace(const std::string& path, const std::vector<TraceEvent>& events) {
  nlohmann::json doc;
  doc["displayTimeUnit"] = "ms";
  doc["otherData"] = {{"furrow.schema", 1}, {"producer", "furrow"}};
  auto& out = doc["traceEvents"] = nlohmann::json::array();
  std::vector<std::string> tracks;
  for (const auto& e : events) {
    auto it = std::find(tracks.begin(), tracks.end(), e.track);
    const auto tid = std::size_t(it - tracks.begin());
    if (it == tracks.end()) {
      tracks.push_back(e.track);
      out.push_back({{"ph", "M"},
                     {"pid", 1},
                     {"tid", tid},
                     {"name", "thread_name"},
                     {"args", {{"name", e.track}}}});
    }
    out.push_back(
        {{"ph", "X"},
         {"pid", 1},
         {"tid", tid},
         {"name", e.name},
         {"ts", e.start_us},
         {"dur", std::max(0.0, e.end_us - e.start_us)},
         {"args", {{"queued_us", e.queued_us}, {"bytes", e.bytes}, {"status", e.status}}}});
  }
  // The graph layer sits below `map`, so it renames its temporary itself.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  remove_stale_temporaries(parent.empty() ? std::filesystem::path(".") : parent);
  const std::string temp = temporary_path_for(path).string();
  {
    std::ofstream f(temp, std::ios::trunc);
    f << doc.dump() << '\n';
    if (!f) {
      std::remove(temp.c_str());
      throw OutputError("graph::write_chrome_trace(): cannot write " + path);
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw OutputError("graph::write_chrome_trace(): cannot rename " + temp + " to " + path + ": " +
                      ec.message());
  }
}

}  // namespace furrow::graph
