#include "furrow/ops/quaternion_log_ops.hpp"

#include <algorithm>
#include <map>

#include "furrow/error.hpp"
#include "furrow/ops/quaternion.hpp"
#include "tile_io.hpp"

namespace furrow::ops {
namespace {

using detail::PlaneGroup;
using detail::require_shape;

Vec3 vec_at(const map::Map& m, std::size_t i, int channels) {
  const std::size_t c = std::size_t(channels);
  return {m.get(c * i), m.get(c * i + 1), m.get(c * i + 2)};
}

}  // namespace

// --- frame carry
map::Map frame_carry_log_reference(const map::Map& logs, const map::Map& n_from,
                                   const map::Map& n_to) {
  const int w = logs.width(), h = logs.height();
  require_shape("frame_carry_log", "the logs", logs, w, h, 3);
  require_shape("frame_carry_log", "n_from", n_from, w, h, 4);
  require_shape("frame_carry_log", "n_to", n_to, w, h, 4);
  map::Map out(w, h, 3);
  for (std::size_t i = 0; i < logs.texel_count(); ++i) {
    Vec3 v = vec_at(logs, i, 3);
    if (n_from.get(4 * i + 3) > 0.0f && n_to.get(4 * i + 3) > 0.0f)
      v = rotate(shortest_arc(vec_at(n_from, i, 4), vec_at(n_to, i, 4)), v);
    out.set(3 * i, v.x);
    out.set(3 * i + 1, v.y);
    out.set(3 * i + 2, v.z);
  }
  return out;
}

map::Map frame_carry_log(const Target& target, const map::Map& logs, const map::Map& n_from,
                         const map::Map& n_to, const Numerics& nu, const Schedule& sc) {
  const int w = logs.width(), h = logs.height();
  require_shape("frame_carry_log", "the logs", logs, w, h, 3);
  require_shape("frame_carry_log", "n_from", n_from, w, h, 4);
  require_shape("frame_carry_log", "n_to", n_to, w, h, 4);
  return detail::run_elementwise(target, "frame_carry_log",
                                 {PlaneGroup{{&logs}}, PlaneGroup{{&n_from}}, PlaneGroup{{&n_to}}},
                                 w, h, 3, nu, sc, {});
}

void frame_carry_log(TileChain& chain, const DeviceTile& logs, const DeviceTile& n_from,
                     const DeviceTile& n_to, const DeviceTile& out) {
  detail::elementwise(chain, "frame_carry_log", {&logs, &n_from, &n_to}, out);
}

// --- blend
namespace {
void check_blend_logs(const BlendLogsInput& in) {
  if (in.logs.empty()) throw InputError("ops::blend_logs(): no detail maps to blend");
  const int w = in.logs[0].width(), h = in.logs[0].height();
  detail::check_blend_weights("blend_logs", in.weights, in.logs.size(), in.regions.size());
  for (const auto& l : in.logs) require_shape("blend_logs", "a log map", l, w, h, 3);
  for (const auto& r : in.regions) require_shape("blend_logs", "a region map", r, w, h, 1);
}
}  // namespace

map::Map blend_logs_reference(const BlendLogsInput& in) {
  check_blend_logs(in);
  const std::size_t K = in.logs.size();
  map::Map out(in.logs[0].width(), in.logs[0].height(), 4);
  for (std::size_t i = 0; i < out.texel_count(); ++i) {
    Vec3 sum_log{};
    Quat sum_q{0, 0, 0, 0};
    float total = 0.0f;
    for (std::size_t k = 0; k < K; ++k) {
      const float w = detail::blend_weight_at(in.regions, in.weights, k, i);
      const Vec3 l = vec_at(in.logs[k], i, 3);
      if (in.mode == BlendMode::nlerp) {
        const Quat q = exp(l);
        sum_q = {sum_q.x + w * q.x, sum_q.y + w * q.y, sum_q.z + w * q.z, sum_q.w + w * q.w};
        total += w;
      } else {
        sum_log = sum_log + w * l;
      }
    }
    Quat q;
    if (in.mode == BlendMode::nlerp) {
      sum_q.w += std::max(0.0f, 1.0f - total);
      q = normalize(sum_q);
      if (in.gain != 1.0f) q = power(q, in.gain);
    } else {
      q = exp(in.gain * sum_log);
    }
    float* o = out.f32() + 4 * i;
    o[0] = q.x;
    o[1] = q.y;
    o[2] = q.z;
    o[3] = q.w;
  }
  return out;
}

map::Map blend_logs(const Target& target, const BlendLogsInput& in, const Numerics& nu,
                    const Schedule& sc) {
  check_blend_logs(in);
  PlaneGroup logs, regions;
  for (const auto& l : in.logs) logs.maps.push_back(&l);
  for (const auto& r : in.regions) regions.maps.push_back(&r);
  return detail::run_elementwise(target, "blend_logs", {logs, regions}, in.logs[0].width(),
                                 in.logs[0].height(), 4, nu, sc,
                                 detail::blend_args(in.weights, in.logs.size(), in.regions.size(),
                                                    in.mode == BlendMode::nlerp, &in.gain),
                                 16);
}

void blend_logs(TileChain& chain, const DeviceTile& logs, const DeviceTile* regions,
                const std::vector<std::vector<float>>& weights, BlendMode mode, float gain,
                const DeviceTile& out) {
  const std::size_t K = std::size_t(logs.planes), R = regions ? std::size_t(regions->planes) : 0;
  detail::check_blend_weights("blend_logs", weights, K, R);
  detail::elementwise(chain, "blend_logs", {&logs, regions}, out,
                      detail::blend_args(weights, K, R, mode == BlendMode::nlerp, &gain), 16);
}

}  // namespace furrow::ops
