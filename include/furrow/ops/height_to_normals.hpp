// A displacement (height) map to a normal map of the displaced plane: n = normalize(-s dh/dx,
// -s dh/dy, 1), central differences inside and one-sided at the borders, s the strength
// (height units per texel). Host code: it turns scanned displacement (such as the Lee
// Perry-Smith 4K map) into the normal maps that the ops and their tests and benchmarks use.
#pragma once

#include "furrow/map/map.hpp"

namespace furrow::ops {

// `height`: channel 0 is read; returns a 3-channel float map.
map::Map height_to_normals(const map::Map& height, float strength);

}  // namespace furrow::ops
