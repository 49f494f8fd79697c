// The transfer's quaternion operations on logs (3-channel maps of log q = half angle times axis,
// ops/quaternion_log_maps.hpp): what the detail files hold and the transfer consumes. Carrying a
// detail into another frame rotates its log vector, the log blend is a weighted sum of logs, a
// gain scales the sum: one exp per texel and scale. Each as a CPU reference (`*_reference`) and
// a device op over tiles, as quaternion_ops.hpp's. Device ops take and return maps of
// numerics.storage precision.
#pragma once

#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/target.hpp"

namespace furrow::ops {

// --- frame carry (docs/method.md 4.3) on a log: l -> rotate(r, l), r = rot(n_from -> n_to),
// where both normals' confidences are > 0 (else l as it is). The log of frame_carry's
// r q conj(r).
map::Map frame_carry_log_reference(const map::Map& logs, const map::Map& n_from,
                                   const map::Map& n_to);
map::Map frame_carry_log(const Target& target, const map::Map& logs, const map::Map& n_from,
                         const map::Map& n_to, const Numerics& nu = {}, const Schedule& sc = {});
void frame_carry_log(TileChain& chain, const DeviceTile& logs, const DeviceTile& n_from,
                     const DeviceTile& n_to, const DeviceTile& out);

// --- blend (docs/method.md 5) of K expressions' logs, then the gain, into a quaternion map.
// The weight of expression i is blend's (regions times a row of weights). Log mode:
// exp(g sum_i w_i l_i); nlerp mode: blend's nlerp of the exp(l_i), then exp(g log q). Equal to
// gain(blend(...)) on the quaternions where |g sum_i w_i l_i| <= pi / 2 (beyond it gain's log
// would take the other sign; this keeps the sum's rotation).
struct BlendLogsInput {
  std::vector<map::Map> logs;               // K log maps (3 channels), one per expression
  std::vector<map::Map> regions;            // R region weight maps (1 channel), may be empty
  std::vector<std::vector<float>> weights;  // K rows of max(R, 1) weights
  BlendMode mode = BlendMode::log;
  float gain = 1.0f;
};
map::Map blend_logs_reference(const BlendLogsInput& in);
map::Map blend_logs(const Target& target, const BlendLogsInput& in, const Numerics& nu = {},
                    const Schedule& sc = {});
// On a chain: `logs` holds the K expressions' logs as planes, `regions` (or none) the R region
// maps as planes; the output is a quaternion map.
void blend_logs(TileChain& chain, const DeviceTile& logs, const DeviceTile* regions,
                const std::vector<std::vector<float>>& weights, BlendMode mode, float gain,
                const DeviceTile& out);

}  // namespace furrow::ops
