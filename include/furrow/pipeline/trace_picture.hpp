// A picture of a run's trace (what `--trace-picture FILE.png` writes; the README's picture):
// one row per track (host stages, host threads and workers, device queues), time from left to
// right with a tick and its seconds along the top, each event a bar with its name where the
// name fits. Host spans that nest take one row per level, the outer one on top; a failed event
// is red. For where a run's time went without opening Perfetto.
#pragma once

#include <vector>

#include "furrow/graph/trace.hpp"
#include "furrow/map/map.hpp"

namespace furrow::pipeline {

// An RGB map `width` pixels wide (at least 400); empty events give a picture that says so.
map::Map trace_picture(const std::vector<graph::TraceEvent>& events, int width = 1600);

}  // namespace furrow::pipeline
