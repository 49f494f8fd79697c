#include "furrow/ops/quaternion_log_maps.hpp"

#include <string>

#include "furrow/error.hpp"
#include "furrow/ops/quaternion.hpp"

namespace furrow::ops {
namespace {

void require_channels(const char* fn, const map::Map& m, int channels) {
  if (m.channels() != channels)
    throw InternalError(std::string(fn) + ": the map has " + std::to_string(m.channels()) +
                        " channels, expected " + std::to_string(channels));
}

// `m` as float: itself, or its conversion held in `tmp`.
const map::Map& as_float(const map::Map& m, map::Map& tmp) {
  if (m.precision() == map::Precision::f32) return m;
  tmp = m.converted(map::Precision::f32);
  return tmp;
}

}  // namespace

map::Map log_map(const map::Map& quaternions) {
  require_channels("ops::log_map()", quaternions, 4);
  map::Map tmp;
  const map::Map& q = as_float(quaternions, tmp);
  map::Map out(q.width(), q.height(), 3);
  const float* in = q.f32();
  float* o = out.f32();
  for (std::size_t i = 0; i < q.texel_count(); ++i) {
    const Vec3 u = log(Quat{in[4 * i], in[4 * i + 1], in[4 * i + 2], in[4 * i + 3]});
    o[3 * i] = u.x;
    o[3 * i + 1] = u.y;
    o[3 * i + 2] = u.z;
  }
  return out;
}

map::Map exp_map(const map::Map& logs) {
  require_channels("ops::exp_map()", logs, 3);
  map::Map tmp;
  const map::Map& u = as_float(logs, tmp);
  map::Map out(u.width(), u.height(), 4);
  const float* in = u.f32();
  float* o = out.f32();
  for (std::size_t i = 0; i < u.texel_count(); ++i) {
    const Quat q = exp(Vec3{in[3 * i], in[3 * i + 1], in[3 * i + 2]});
    o[4 * i] = q.x;
    o[4 * i + 1] = q.y;
    o[4 * i + 2] = q.z;
    o[4 * i + 3] = q.w;
  }
  return out;
}

}  // namespace furrow::ops
