#include "furrow/ops/quaternion_ops.hpp"

#include <algorithm>
#include <functional>
#include <map>

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"
#include "furrow/ops/quaternion.hpp"
#include "tile_io.hpp"

namespace furrow::ops {
namespace {

using detail::PlaneGroup;
using detail::require_shape;

Quat quat_at(const map::Map& m, std::size_t i) {
  return {m.get(4 * i), m.get(4 * i + 1), m.get(4 * i + 2), m.get(4 * i + 3)};
}
Vec3 xyz_at(const map::Map& m, std::size_t i) {
  return {m.get(4 * i), m.get(4 * i + 1), m.get(4 * i + 2)};
}
float w_at(const map::Map& m, std::size_t i) {
  return m.get(4 * i + 3);
}
void put(map::Map& m, std::size_t i, Quat q) {
  float* o = m.f32() + 4 * i;
  o[0] = q.x;
  o[1] = q.y;
  o[2] = q.z;
  o[3] = q.w;
}

// A reference op: a float map of `like`'s size with one quaternion per texel from f(i).
map::Map per_texel(const map::Map& like, const std::function<Quat(std::size_t)>& f) {
  map::Map out(like.width(), like.height(), 4);
  for (std::size_t i = 0; i < like.texel_count(); ++i) put(out, i, f(i));
  return out;
}

}  // namespace

namespace {

constexpr auto k_cancel_form_names = name_table<CancelForm>(
    "cancel form", {{CancelForm::object, "object"}, {CancelForm::frame, "frame"}});
constexpr auto k_blend_mode_names =
    name_table<BlendMode>("blend mode", {{BlendMode::log, "log"}, {BlendMode::nlerp, "nlerp"}});

}  // namespace

const char* to_string(CancelForm f) {
  return k_cancel_form_names.name(f);
}
CancelForm parse_cancel_form(const std::string& text) {
  return k_cancel_form_names.parse<UsageError>(text, "ops::parse_cancel_form()");
}
const char* to_string(BlendMode m) {
  return k_blend_mode_names.name(m);
}
BlendMode parse_blend_mode(const std::string& text) {
  return k_blend_mode_names.parse<UsageError>(text, "ops::parse_blend_mode()");
}

// --- build
map::Map build_detail_reference(const map::Map& n_s, const map::Map& n_prev, float threshold) {
  require_shape("build_detail", "n_s", n_s, n_s.width(), n_s.height(), 4);
  require_shape("build_detail", "n_prev", n_prev, n_s.width(), n_s.height(), 4);
  return per_texel(n_s, [&](std::size_t i) {
    if (w_at(n_s, i) >= threshold && w_at(n_prev, i) > 0.0f)
      return shortest_arc(xyz_at(n_s, i), xyz_at(n_prev, i));
    return Quat{};
  });
}

map::Map build_detail(const Target& target, const map::Map& n_s, const map::Map& n_prev,
                      float threshold, const Numerics& nu, const Schedule& sc) {
  require_shape("build_detail", "n_s", n_s, n_s.width(), n_s.height(), 4);
  require_shape("build_detail", "n_prev", n_prev, n_s.width(), n_s.height(), 4);
  return detail::run_elementwise(
      target, "build_detail", {PlaneGroup{{&n_s}}, PlaneGroup{{&n_prev}}}, n_s.width(),
      n_s.height(), 4, nu, sc,
      [&](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, threshold); });
}

void build_detail(TileChain& chain, const DeviceTile& n_s, const DeviceTile& n_prev,
                  const DeviceTile& out, float threshold) {
  detail::elementwise(
      chain, "build_detail", {&n_s, &n_prev}, out,
      [threshold](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, threshold); });
}

// --- cancel
map::Map cancel_reference(const map::Map& q_i, const map::Map& q_0, CancelForm form,
                          const map::Map* n_0, const map::Map* n_i) {
  require_shape("cancel", "q_i", q_i, q_i.width(), q_i.height(), 4);
  require_shape("cancel", "q_0", q_0, q_i.width(), q_i.height(), 4);
  if (form == CancelForm::object)
    return per_texel(q_i,
                     [&](std::size_t i) { return mul(quat_at(q_i, i), conj(quat_at(q_0, i))); });
  if (!n_0 || !n_i)
    throw InternalError("ops::cancel_reference(): the frame form needs n_0 and n_i");
  require_shape("cancel", "n_0", *n_0, q_i.width(), q_i.height(), 4);
  require_shape("cancel", "n_i", *n_i, q_i.width(), q_i.height(), 4);
  return per_texel(q_i, [&](std::size_t i) {
    Quat r{};
    if (w_at(*n_0, i) > 0.0f && w_at(*n_i, i) > 0.0f)
      r = shortest_arc(xyz_at(*n_0, i), xyz_at(*n_i, i));
    const Quat carried = mul(mul(r, quat_at(q_0, i)), conj(r));
    return mul(quat_at(q_i, i), conj(carried));
  });
}

map::Map cancel(const Target& target, const map::Map& q_i, const map::Map& q_0, CancelForm form,
                const map::Map* n_0, const map::Map* n_i, const Numerics& nu, const Schedule& sc) {
  const int w = q_i.width(), h = q_i.height();
  require_shape("cancel", "q_i", q_i, w, h, 4);
  require_shape("cancel", "q_0", q_0, w, h, 4);
  if (form == CancelForm::object)
    return detail::run_elementwise(target, "cancel_object",
                                   {PlaneGroup{{&q_i}}, PlaneGroup{{&q_0}}}, w, h, 4, nu, sc);
  if (!n_0 || !n_i) throw InternalError("ops::cancel(): the frame form needs n_0 and n_i");
  require_shape("cancel", "n_0", *n_0, w, h, 4);
  require_shape("cancel", "n_i", *n_i, w, h, 4);
  return detail::run_elementwise(
      target, "cancel_frame",
      {PlaneGroup{{&q_i}}, PlaneGroup{{&q_0}}, PlaneGroup{{n_0}}, PlaneGroup{{n_i}}}, w, h, 4, nu,
      sc);
}

void cancel(TileChain& chain, const DeviceTile& q_i, const DeviceTile& q_0, CancelForm form,
            const DeviceTile* n_0, const DeviceTile* n_i, const DeviceTile& out) {
  if (form == CancelForm::object) {
    detail::elementwise(chain, "cancel_object", {&q_i, &q_0}, out);
    return;
  }
  if (!n_0 || !n_i) throw InternalError("ops::cancel(): the frame form needs n_0 and n_i");
  detail::elementwise(chain, "cancel_frame", {&q_i, &q_0, n_0, n_i}, out);
}

// --- frame carry
map::Map frame_carry_reference(const map::Map& q, const map::Map& n_from, const map::Map& n_to) {
  require_shape("frame_carry", "q", q, q.width(), q.height(), 4);
  require_shape("frame_carry", "n_from", n_from, q.width(), q.height(), 4);
  require_shape("frame_carry", "n_to", n_to, q.width(), q.height(), 4);
  return per_texel(q, [&](std::size_t i) {
    Quat v = quat_at(q, i);
    if (w_at(n_from, i) > 0.0f && w_at(n_to, i) > 0.0f) {
      const Quat r = shortest_arc(xyz_at(n_from, i), xyz_at(n_to, i));
      v = mul(mul(r, v), conj(r));
    }
    return v;
  });
}

map::Map frame_carry(const Target& target, const map::Map& q, const map::Map& n_from,
                     const map::Map& n_to, const Numerics& nu, const Schedule& sc) {
  const int w = q.width(), h = q.height();
  require_shape("frame_carry", "q", q, w, h, 4);
  require_shape("frame_carry", "n_from", n_from, w, h, 4);
  require_shape("frame_carry", "n_to", n_to, w, h, 4);
  return detail::run_elementwise(target, "frame_carry",
                                 {PlaneGroup{{&q}}, PlaneGroup{{&n_from}}, PlaneGroup{{&n_to}}}, w,
                                 h, 4, nu, sc);
}

void frame_carry(TileChain& chain, const DeviceTile& q, const DeviceTile& n_from,
                 const DeviceTile& n_to, const DeviceTile& out) {
  detail::elementwise(chain, "frame_carry", {&q, &n_from, &n_to}, out);
}

// --- compose
map::Map compose_reference(const std::vector<map::Map>& scales) {
  if (scales.empty()) throw InternalError("ops::compose_reference(): no scales");
  for (const auto& s : scales)
    require_shape("compose", "a scale", s, scales[0].width(), scales[0].height(), 4);
  return per_texel(scales[0], [&](std::size_t i) {
    Quat Q = quat_at(scales[0], i);
    for (std::size_t s = 1; s < scales.size(); ++s) Q = mul(Q, quat_at(scales[s], i));
    return Q;
  });
}

map::Map compose(const Target& target, const std::vector<map::Map>& scales, const Numerics& nu,
                 const Schedule& sc) {
  if (scales.empty()) throw InternalError("ops::compose(): no scales");
  PlaneGroup group;
  for (const auto& s : scales) {
    require_shape("compose", "a scale", s, scales[0].width(), scales[0].height(), 4);
    group.maps.push_back(&s);
  }
  return detail::run_elementwise(
      target, "compose", {group}, scales[0].width(), scales[0].height(), 4, nu, sc,
      [&](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(scales.size())); });
}

void compose(TileChain& chain, const DeviceTile& scales, const DeviceTile& out) {
  const int n = scales.planes;
  detail::elementwise(chain, "compose", {&scales}, out,
                      [n](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(n)); });
}

// --- blend
namespace {
void check_blend(const BlendInput& in) {
  if (in.details.empty()) throw InputError("ops::blend(): no detail maps to blend");
  const int w = in.details[0].width(), h = in.details[0].height();
  detail::check_blend_weights("blend", in.weights, in.details.size(), in.regions.size());
  for (const auto& d : in.details) require_shape("blend", "a detail map", d, w, h, 4);
  for (const auto& r : in.regions) require_shape("blend", "a region map", r, w, h, 1);
}
}  // namespace

map::Map blend_reference(const BlendInput& in) {
  check_blend(in);
  const std::size_t K = in.details.size();
  return per_texel(in.details[0], [&](std::size_t i) {
    Vec3 sum_log{};
    Quat sum_q{0, 0, 0, 0};
    float total = 0.0f;
    for (std::size_t k = 0; k < K; ++k) {
      const float w = detail::blend_weight_at(in.regions, in.weights, k, i);
      const Quat q = quat_at(in.details[k], i);
      if (in.mode == BlendMode::nlerp) {
        const Quat c = canonical(q);
        sum_q = {sum_q.x + w * c.x, sum_q.y + w * c.y, sum_q.z + w * c.z, sum_q.w + w * c.w};
        total += w;
      } else {
        sum_log = sum_log + w * log(q);
      }
    }
    if (in.mode == BlendMode::nlerp) {
      sum_q.w += std::max(0.0f, 1.0f - total);
      return normalize(sum_q);
    }
    return exp(sum_log);
  });
}

map::Map blend(const Target& target, const BlendInput& in, const Numerics& nu, const Schedule& sc) {
  check_blend(in);
  PlaneGroup details, regions;
  for (const auto& d : in.details) details.maps.push_back(&d);
  for (const auto& r : in.regions) regions.maps.push_back(&r);
  return detail::run_elementwise(target, "blend", {details, regions}, in.details[0].width(),
                                 in.details[0].height(), 4, nu, sc,
                                 detail::blend_args(in.weights, in.details.size(),
                                                    in.regions.size(), in.mode == BlendMode::nlerp),
                                 16);
}

void blend(TileChain& chain, const DeviceTile& details, const DeviceTile* regions,
           const std::vector<std::vector<float>>& weights, BlendMode mode, const DeviceTile& out) {
  const std::size_t K = std::size_t(details.planes), R = regions ? std::size_t(regions->planes) : 0;
  detail::check_blend_weights("blend", weights, K, R);
  detail::elementwise(chain, "blend", {&details, regions}, out,
                      detail::blend_args(weights, K, R, mode == BlendMode::nlerp), 16);
}

// --- gain
map::Map gain_reference(const map::Map& q, float g) {
  require_shape("gain", "q", q, q.width(), q.height(), 4);
  return per_texel(q, [&](std::size_t i) { return power(quat_at(q, i), g); });
}

map::Map gain(const Target& target, const map::Map& q, float g, const Numerics& nu,
              const Schedule& sc) {
  require_shape("gain", "q", q, q.width(), q.height(), 4);
  return detail::run_elementwise(
      target, "gain", {PlaneGroup{{&q}}}, q.width(), q.height(), 4, nu, sc,
      [&](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, g); }, 16);
}

void gain(TileChain& chain, const DeviceTile& q, float g, const DeviceTile& out) {
  detail::elementwise(
      chain, "gain", {&q}, out, [g](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, g); },
      16);
}

// --- apply
namespace {
// 3-channel normals get a support channel of 1 so that the kernel sees float4.
const map::Map& with_support(const map::Map& normals, map::Map& tmp) {
  if (normals.channels() == 4) return normals;
  if (normals.channels() != 3)
    throw InputError("ops::apply(): the normal map has " + std::to_string(normals.channels()) +
                     " channel(s); expected 3 or 4");
  tmp = map::Map(normals.width(), normals.height(), 4);
  for (std::size_t i = 0; i < normals.texel_count(); ++i) {
    for (int c = 0; c < 3; ++c)
      tmp.set(4 * i + std::size_t(c), normals.get(3 * i + std::size_t(c)));
    tmp.set(4 * i + 3, 1.0f);
  }
  return tmp;
}

map::Map drop_support(const map::Map& m4, int channels) {
  if (channels == 4) return m4;
  map::Map out(m4.width(), m4.height(), 3, m4.precision());
  for (std::size_t i = 0; i < m4.texel_count(); ++i)
    for (int c = 0; c < 3; ++c) out.set(3 * i + std::size_t(c), m4.get(4 * i + std::size_t(c)));
  return out;
}
}  // namespace

map::Map apply_reference(const map::Map& normals, const map::Map& Q, const map::Map* t) {
  map::Map tmp;
  const map::Map& n4 = with_support(normals, tmp);
  require_shape("apply", "Q", Q, normals.width(), normals.height(), 4);
  if (t) require_shape("apply", "t", *t, normals.width(), normals.height(), 1);
  map::Map out(normals.width(), normals.height(), 4);
  for (std::size_t i = 0; i < n4.texel_count(); ++i) {
    Vec3 v = xyz_at(n4, i);
    const float support = w_at(n4, i);
    if (support > 0.0f) {
      Quat q = quat_at(Q, i);
      if (t && t->get(i) != 1.0f) q = power(q, t->get(i));  // Q^1 = Q, as the kernel takes it
      v = rotate(q, v);
    }
    put(out, i, Quat{v.x, v.y, v.z, support});
  }
  return drop_support(out, normals.channels());
}

map::Map apply(const Target& target, const map::Map& normals, const map::Map& Q, const map::Map* t,
               const Numerics& nu, const Schedule& sc) {
  map::Map tmp;
  const map::Map& n4 = with_support(normals, tmp);
  const int w = normals.width(), h = normals.height();
  require_shape("apply", "Q", Q, w, h, 4);
  if (t) require_shape("apply", "t", *t, w, h, 1);
  PlaneGroup tg;
  if (t) tg.maps.push_back(t);
  map::Map out = detail::run_elementwise(
      target, "apply", {PlaneGroup{{&n4}}, PlaneGroup{{&Q}}, tg}, w, h, 4, nu, sc,
      [&](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(t ? 1 : 0)); });
  return drop_support(out, normals.channels());
}

void apply(TileChain& chain, const DeviceTile& normals, const DeviceTile& Q, const DeviceTile* t,
           const DeviceTile& out) {
  if (normals.channels != 4 || out.channels != 4)
    throw InternalError("ops::apply(): on a chain the normals are 4 channels (n, support)");
  const int has_t = t ? 1 : 0;
  detail::elementwise(
      chain, "apply", {&normals, &Q, t}, out,
      [has_t](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(has_t)); });
}

// --- weighted rotation
map::Map weighted_rotation_reference(const map::Map& normals, const map::Map& Q,
                                     const map::Map* t) {
  require_shape("weighted_rotation", "normals", normals, Q.width(), Q.height(), 4);
  require_shape("weighted_rotation", "Q", Q, normals.width(), normals.height(), 4);
  if (t) require_shape("weighted_rotation", "t", *t, normals.width(), normals.height(), 1);
  map::Map out(normals.width(), normals.height(), 4);
  for (std::size_t i = 0; i < normals.texel_count(); ++i) {
    Quat q{0, 0, 0, 0};  // none, off the support
    if (w_at(normals, i) > 0.0f) {
      q = quat_at(Q, i);
      if (t && t->get(i) != 1.0f) q = power(q, t->get(i));
      q = canonical(q);
    }
    put(out, i, q);
  }
  return out;
}

map::Map weighted_rotation(const Target& target, const map::Map& normals, const map::Map& Q,
                           const map::Map* t, const Numerics& nu, const Schedule& sc) {
  const int w = normals.width(), h = normals.height();
  require_shape("weighted_rotation", "normals", normals, w, h, 4);
  require_shape("weighted_rotation", "Q", Q, w, h, 4);
  if (t) require_shape("weighted_rotation", "t", *t, w, h, 1);
  PlaneGroup tg;
  if (t) tg.maps.push_back(t);
  return detail::run_elementwise(
      target, "weighted_rotation", {PlaneGroup{{&normals}}, PlaneGroup{{&Q}}, tg}, w, h, 4, nu, sc,
      [&](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(t ? 1 : 0)); });
}

void weighted_rotation(TileChain& chain, const DeviceTile& normals, const DeviceTile& Q,
                       const DeviceTile* t, const DeviceTile& out) {
  if (normals.channels != 4 || Q.channels != 4 || out.channels != 4)
    throw InternalError(
        "ops::weighted_rotation(): on a chain the normals (n, support), Q and the output are 4 "
        "channels");
  const int has_t = t ? 1 : 0;
  detail::elementwise(
      chain, "weighted_rotation", {&normals, &Q, t}, out,
      [has_t](graph::DeviceCall&, cl::Kernel& k, int a) { k.setArg(a, cl_int(has_t)); });
}

}  // namespace furrow::ops
