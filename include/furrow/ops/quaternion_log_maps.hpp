// Quaternion maps as their logarithms: what the detail files store (docs/method.md 3,
// "Detail files"). A unit quaternion's log is half its angle times its axis, three numbers instead
// of four, and what the transfer works in: carrying a detail into another frame rotates its log
// vector, the log blend is a weighted sum of them, a gain scales one.
//
// Host functions (file conversion, not device ops), formula for formula ops::log and ops::exp
// of quaternion.hpp, texel by texel.
#pragma once

#include "furrow/map/map.hpp"

namespace furrow::ops {

// 4-channel unit quaternions (x y z w) -> 3-channel float logs, taken on the canonical sign
// (w >= 0) so that q and -q give the same log. Throws InternalError on another channel count.
map::Map log_map(const map::Map& quaternions);

// 3-channel logs (any precision) -> 4-channel float unit quaternions; the inverse of log_map
// up to float rounding.
map::Map exp_map(const map::Map& logs);

}  // namespace furrow::ops
