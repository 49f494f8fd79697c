// The elementwise quaternion operations of docs/method.md 2 to 5, each as a CPU reference
// (`*_reference`) and a device op over tiles. Maps are 4-channel (x, y, z, w) quaternion maps
// or 4-channel normal maps (nx, ny, nz, c), c the confidence or support. A texel whose normal
// map has c <= 0 (off the support) passes through untouched (quaternions: the identity).
//
// Device ops take and return maps of numerics.storage precision (inputs of another precision
// are converted first).
#pragma once

#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tile_chain.hpp"

namespace furrow::ops {

// --- build: q_s = shortest arc from n_s to n_{s-1} (docs/method.md 2). Texels where n_s's
// confidence n_s.w < threshold, or n_{s-1}.w <= 0, get the identity.
map::Map build_detail_reference(const map::Map& n_s, const map::Map& n_prev, float threshold);
map::Map build_detail(const Target& target, const map::Map& n_s, const map::Map& n_prev,
                      float threshold, const Numerics& nu = {}, const Schedule& sc = {});
// On a chain (ops/tile_chain.hpp): tiles of the same size; the same texels as the call above.
void build_detail(TileChain& chain, const DeviceTile& n_s, const DeviceTile& n_prev,
                  const DeviceTile& out, float threshold);

// --- cancel (docs/method.md 3). Object space: q_i (x) conj(q_0). Frame form: q_i (x) conj(r q_0
// conj(r)), r = rot(n_0 -> n_i), the shortest arc between the neutral's and the expression's
// normals at this scale (4-channel maps as blur() gives them).
enum class CancelForm { object, frame };
const char* to_string(CancelForm f);
CancelForm parse_cancel_form(const std::string& text);

map::Map cancel_reference(const map::Map& q_i, const map::Map& q_0, CancelForm form,
                          const map::Map* n_0 = nullptr, const map::Map* n_i = nullptr);
map::Map cancel(const Target& target, const map::Map& q_i, const map::Map& q_0, CancelForm form,
                const map::Map* n_0 = nullptr, const map::Map* n_i = nullptr,
                const Numerics& nu = {}, const Schedule& sc = {});
void cancel(TileChain& chain, const DeviceTile& q_i, const DeviceTile& q_0, CancelForm form,
            const DeviceTile* n_0, const DeviceTile* n_i, const DeviceTile& out);

// --- frame carry (docs/method.md 4.3): q -> r q conj(r), r = rot(n_from -> n_to): a detail
// from the example's frame (its blurred normal n_from) into the target's (n_to).
map::Map frame_carry_reference(const map::Map& q, const map::Map& n_from, const map::Map& n_to);
map::Map frame_carry(const Target& target, const map::Map& q, const map::Map& n_from,
                     const map::Map& n_to, const Numerics& nu = {}, const Schedule& sc = {});
void frame_carry(TileChain& chain, const DeviceTile& q, const DeviceTile& n_from,
                 const DeviceTile& n_to, const DeviceTile& out);

// --- compose across scales: Q = q_1 (x) q_2 (x) ... (x) q_n with scales[0] = q_1 the finest, so
// that Q n conj(Q) applies the coarsest detail q_n first (docs/method.md 4.3).
map::Map compose_reference(const std::vector<map::Map>& scales);
map::Map compose(const Target& target, const std::vector<map::Map>& scales, const Numerics& nu = {},
                 const Schedule& sc = {});
// On a chain: `scales` holds the scales as planes, the finest first.
void compose(TileChain& chain, const DeviceTile& scales, const DeviceTile& out);

// --- blend (docs/method.md 5). The weight of expression i at a texel is
//   w_i(x) = sum_r regions[r](x) * weights[i][r]
// with `regions` 1-channel feathered region weight maps (none: one region of weight 1, so
// weights[i] has one entry). Log mode: exp(sum_i w_i log q_i), additive. Nlerp mode, the
// paper's: normalize(w_0 1 + sum_i w_i s_i q_i), s_i aligning q_i to the identity's hemisphere
// and w_0 = max(0, 1 - sum_i w_i).
enum class BlendMode { log, nlerp };
const char* to_string(BlendMode m);
BlendMode parse_blend_mode(const std::string& text);

struct BlendInput {
  std::vector<map::Map> details;            // K quaternion maps, one per expression
  std::vector<map::Map> regions;            // R region weight maps (1 channel), may be empty
  std::vector<std::vector<float>> weights;  // K rows of max(R, 1) weights
  BlendMode mode = BlendMode::log;
};
map::Map blend_reference(const BlendInput& in);
map::Map blend(const Target& target, const BlendInput& in, const Numerics& nu = {},
               const Schedule& sc = {});
// On a chain: `details` holds the K expressions as planes, `regions` (or none) the R region
// maps as planes, 1 channel.
void blend(TileChain& chain, const DeviceTile& details, const DeviceTile* regions,
           const std::vector<std::vector<float>>& weights, BlendMode mode, const DeviceTile& out);

// --- gain: q^g = exp(g log q).
map::Map gain_reference(const map::Map& q, float g);
map::Map gain(const Target& target, const map::Map& q, float g, const Numerics& nu = {},
              const Schedule& sc = {});
void gain(TileChain& chain, const DeviceTile& q, float g, const DeviceTile& out);

// --- apply (docs/method.md 4.3): n_out = Q^t n conj(Q^t), Q^t = exp(t log Q), t the transfer
// weight map (1 channel, in [0, 1]; none: 1; where it is 1, Q itself, not exp(log Q), which
// differs by rounding). `normals` has 3 or 4 channels; the output has
// the same channels, .w (the support) copied, and off-support texels (w <= 0 when present)
// untouched.
map::Map apply_reference(const map::Map& normals, const map::Map& Q, const map::Map* t = nullptr);
map::Map apply(const Target& target, const map::Map& normals, const map::Map& Q,
               const map::Map* t = nullptr, const Numerics& nu = {}, const Schedule& sc = {});
// On a chain: 4-channel normals (n, support) and output.
void apply(TileChain& chain, const DeviceTile& normals, const DeviceTile& Q, const DeviceTile* t,
           const DeviceTile& out);

// --- weighted rotation: what apply turns each normal by, as a map of its own (4 channels): Q^t
// where the support (normals' .w, 4 channels) is positive, canonical (w >= 0); elsewhere none,
// (0, 0, 0, 0), so that a resampling's taps off the surface add nothing to its blend and the
// covered ones, made unit, give the detail whole at the surface's edges. A frame resamples it
// into the target's own UVs and turns the own normals by it
// (docs/method.md 4.2), rather than resampling the turned normals, whose large scale would blend
// the two sides of a fold. The same quaternions as apply's, bit for bit.
map::Map weighted_rotation_reference(const map::Map& normals, const map::Map& Q,
                                     const map::Map* t = nullptr);
map::Map weighted_rotation(const Target& target, const map::Map& normals, const map::Map& Q,
                           const map::Map* t = nullptr, const Numerics& nu = {},
                           const Schedule& sc = {});
void weighted_rotation(TileChain& chain, const DeviceTile& normals, const DeviceTile& Q,
                       const DeviceTile* t, const DeviceTile& out);

}  // namespace furrow::ops
