#include <doctest/doctest.h>

#include "furrow/pipeline/trace_picture.hpp"

using namespace furrow;

namespace {

bool is_background(const map::Map& m, int x, int y) {
  return m.get(x, y, 0) < 0.1f && m.get(x, y, 1) < 0.1f && m.get(x, y, 2) < 0.1f;
}

}  // namespace

TEST_CASE("a trace picture has a row per track and level, and bars where the events are") {
  // A 10 s run: a stage with a part nested in it on the host, a task on the device, a failed
  // write on a worker.
  const std::vector<graph::TraceEvent> events{
      {"setup", "host main", 0, 0, 10e6, 0, "done"},
      {"bake", "host main", 0, 1e6, 4e6, 0, "done"},
      {"blur", "device 0 compute", 0, 5e6, 6e6, 0, "done"},
      {"write", "host worker 1", 0, 8e6, 10e6, 0, "failed"},
  };
  const map::Map m = pipeline::trace_picture(events, 1000);
  CHECK(m.width() == 1000);
  CHECK(m.channels() == 3);
  // Rows: host main takes two levels (setup, bake inside it), then the worker, then the device
  // (host tracks first, whatever their order in the trace).
  const int axis = 22, row = 14;
  const int main0 = axis, main1 = axis + row, worker = axis + 2 * row + 4,
            device = worker + row + 4;
  CHECK(m.height() >= device + row);
  // Time runs from x = 150 (0 s) to x = 992 (10 s).
  const auto x_of = [](double s) { return 150 + int(s / 10 * (992 - 150)); };
  const int mid = row / 2;
  CHECK_FALSE(is_background(m, x_of(0.5), main0 + mid));  // setup, all along
  CHECK_FALSE(is_background(m, x_of(9.5), main0 + mid));
  CHECK_FALSE(is_background(m, x_of(2.5), main1 + mid));  // bake, 1 to 4 s
  CHECK(is_background(m, x_of(6.3), main1 + mid));        // (between the ticks at whole seconds)
  CHECK(is_background(m, x_of(2.5), device + mid));       // blur, 5 to 6 s only
  CHECK_FALSE(is_background(m, x_of(5.5), device + mid));
  // The failed write is red.
  const int wx = x_of(9.8), wy = worker + row - 3;
  CHECK(m.get(wx, wy, 0) > 0.7f);
  CHECK(m.get(wx, wy, 1) < 0.3f);
  // Nothing to show is said so, not an error.
  CHECK(pipeline::trace_picture({}, 600).width() == 600);
}
