// ops/quaternion_log_ops.hpp and ops/quaternion_log_maps.hpp: the transfer's ops on logs, on the
// device against their CPU references, bitwise the same on every schedule, and within 1e-4
// degrees of the quaternion path they replace (frame_carry, blend, gain).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/map.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"
#include "furrow/ops/quaternion_log_ops.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "test_support.hpp"

namespace fmap = furrow::map;
namespace ops = furrow::ops;
using ops::Quat;
using ops::Vec3;

namespace {

furrow::opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (;;) {
    const Vec3 v{g(rng), g(rng), g(rng)};
    if (ops::length(v) > 1e-3f) return ops::normalize(v);
  }
}

// Details as extraction makes them: rotations of up to `max_deg` about random axes, both signs
// of w (a log is taken on the canonical one).
fmap::Map detail_map(int w, int h, std::mt19937& rng, float max_deg) {
  std::uniform_real_distribution<float> angle(0.0f, max_deg * 3.14159265f / 180.0f);
  std::uniform_int_distribution<int> sign(0, 1);
  fmap::Map m(w, h, 4);
  for (std::size_t i = 0; i < m.texel_count(); ++i) {
    const Vec3 a = random_unit(rng);
    const float t = angle(rng), s = std::sin(0.5f * t), c = std::cos(0.5f * t);
    const float k = sign(rng) ? -1.0f : 1.0f;
    const float q[4] = {k * s * a.x, k * s * a.y, k * s * a.z, k * c};
    for (int j = 0; j < 4; ++j) m.set(4 * i + std::size_t(j), q[j]);
  }
  return m;
}

// Frames: unit normals near +z with confidences, some 0 (off the support).
fmap::Map frame_map(int w, int h, std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 0.4f);
  std::uniform_int_distribution<int> pick(0, 7);
  fmap::Map m(w, h, 4);
  for (std::size_t i = 0; i < m.texel_count(); ++i) {
    const Vec3 n = ops::normalize(Vec3{g(rng), g(rng), 1.0f});
    m.set(4 * i, n.x);
    m.set(4 * i + 1, n.y);
    m.set(4 * i + 2, n.z);
    m.set(4 * i + 3, pick(rng) == 0 ? 0.0f : 0.8f);
  }
  return m;
}

fmap::Map scalar_map(int w, int h, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  fmap::Map m(w, h, 1);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, u(rng));
  return m;
}

using furrow::test::max_rotation_deg;

bool same_bytes(const fmap::Map& a, const fmap::Map& b) {
  return a.byte_size() == b.byte_size() && std::memcmp(a.data(), b.data(), a.byte_size()) == 0;
}

}  // namespace

TEST_CASE("log maps: exp_map inverts log_map to float rounding, on the canonical sign") {
  std::mt19937 rng(61);
  const fmap::Map q = detail_map(23, 11, rng, 170.0f);
  const fmap::Map l = ops::log_map(q);
  REQUIRE(l.channels() == 3);
  const fmap::Map back = ops::exp_map(l);
  CHECK(max_rotation_deg(back, q) < 1e-4);
  for (std::size_t i = 0; i < back.texel_count(); ++i) REQUIRE(back.get(4 * i + 3) >= 0.0f);
  CHECK_THROWS_AS(ops::log_map(l), furrow::InternalError);
  CHECK_THROWS_AS(ops::exp_map(q), furrow::InternalError);
}

TEST_CASE("frame_carry_log and blend_logs on the device match their references") {
  std::mt19937 rng(62);
  for (const auto& size : {std::pair{1, 1}, std::pair{7, 5}, std::pair{37, 23}}) {
    const int w = size.first, h = size.second;  // not a structured binding: CAPTURE's lambda
    CAPTURE(w);
    CAPTURE(h);
    const fmap::Map l = ops::log_map(detail_map(w, h, rng, 40.0f));
    const fmap::Map a = frame_map(w, h, rng), b = frame_map(w, h, rng);
    CHECK(furrow::test::max_abs_diff(ops::frame_carry_log(runtime(), l, a, b, {}, {16, 64, 4}),
                                     ops::frame_carry_log_reference(l, a, b)) < 1e-6);
    ops::BlendLogsInput in;
    for (int k = 0; k < 3; ++k) in.logs.push_back(ops::log_map(detail_map(w, h, rng, 30.0f)));
    for (const auto mode : {ops::BlendMode::log, ops::BlendMode::nlerp})
      for (const float gain : {1.0f, 1.7f}) {
        CAPTURE(ops::to_string(mode));
        CAPTURE(gain);
        in.mode = mode;
        in.gain = gain;
        in.regions.clear();
        in.weights = {{0.3f}, {0.9f}, {0.25f}};
        CHECK(furrow::test::max_abs_diff(ops::blend_logs(runtime(), in, {}, {16, 64, 4}),
                                         ops::blend_logs_reference(in)) < 1e-5);
        in.regions = {scalar_map(w, h, rng), scalar_map(w, h, rng)};
        in.weights = {{0.2f, 1.1f}, {0.6f, 0.1f}, {0.9f, 0.4f}};
        CHECK(furrow::test::max_abs_diff(ops::blend_logs(runtime(), in, {}, {16, 64, 4}),
                                         ops::blend_logs_reference(in)) < 1e-5);
      }
  }
}

TEST_CASE("the log ops give the same bytes on every tiling, work-group and texels per item") {
  std::mt19937 rng(63);
  const int W = 37, H = 23;
  const fmap::Map l = ops::log_map(detail_map(W, H, rng, 40.0f));
  const fmap::Map a = frame_map(W, H, rng), b = frame_map(W, H, rng);
  ops::BlendLogsInput in;
  for (int k = 0; k < 2; ++k) in.logs.push_back(ops::log_map(detail_map(W, H, rng, 30.0f)));
  in.regions = {scalar_map(W, H, rng)};
  in.weights = {{0.7f}, {1.1f}};
  in.gain = 1.3f;
  const auto carry = ops::frame_carry_log(runtime(), l, a, b, {}, {4096, 0, 1});
  const auto blended = ops::blend_logs(runtime(), in, {}, {4096, 0, 1});
  for (const int tile : {16, 2048})
    for (const int wg : {0, 16, 64})
      for (const int tpi : {1, 4, 16}) {
        CAPTURE(tile);
        CAPTURE(wg);
        CAPTURE(tpi);
        CHECK(same_bytes(ops::frame_carry_log(runtime(), l, a, b, {}, {tile, wg, tpi}), carry));
        CHECK(same_bytes(ops::blend_logs(runtime(), in, {}, {tile, wg, tpi}), blended));
      }
}

TEST_CASE("carrying, blending and gaining logs agrees with the quaternion path within 1e-4 deg") {
  std::mt19937 rng(64);
  const int W = 41, H = 29;
  std::vector<fmap::Map> details, logs;
  for (int k = 0; k < 3; ++k) {
    details.push_back(detail_map(W, H, rng, 25.0f));
    logs.push_back(ops::log_map(details.back()));
  }
  const fmap::Map from = frame_map(W, H, rng), to = frame_map(W, H, rng);
  const std::vector<fmap::Map> regions = {scalar_map(W, H, rng), scalar_map(W, H, rng)};
  const std::vector<std::vector<float>> weights = {{0.5f, 1.2f}, {0.8f, 0.3f}, {0.4f, 0.6f}};
  for (const auto mode : {ops::BlendMode::log, ops::BlendMode::nlerp})
    for (const float gain : {1.0f, 1.5f}) {
      CAPTURE(ops::to_string(mode));
      CAPTURE(gain);
      ops::BlendInput q;
      ops::BlendLogsInput l;
      for (int k = 0; k < 3; ++k) {
        q.details.push_back(ops::frame_carry(runtime(), details[std::size_t(k)], from, to));
        l.logs.push_back(ops::frame_carry_log(runtime(), logs[std::size_t(k)], from, to));
      }
      q.regions = l.regions = regions;
      q.weights = l.weights = weights;
      q.mode = l.mode = mode;
      l.gain = gain;
      fmap::Map before = ops::blend(runtime(), q);
      if (gain != 1.0f) before = ops::gain(runtime(), before, gain);
      CHECK(max_rotation_deg(ops::blend_logs(runtime(), l), before) < 1e-4);
    }
}

TEST_CASE("the log ops in half storage stay within half rounding of their references") {
  std::mt19937 rng(65);
  const int W = 37, H = 23;
  const ops::Numerics half{fmap::Precision::f16, ops::BlurAlgorithm::direct};
  const fmap::Map l = ops::log_map(detail_map(W, H, rng, 40.0f));
  const fmap::Map a = frame_map(W, H, rng), b = frame_map(W, H, rng);
  const auto carried = ops::frame_carry_log(runtime(), l, a, b, half);
  CHECK(carried.precision() == fmap::Precision::f16);
  CHECK(furrow::test::max_abs_diff(carried.converted(fmap::Precision::f32),
                                   ops::frame_carry_log_reference(l, a, b)) < 2e-3);
  ops::BlendLogsInput in;
  for (int k = 0; k < 2; ++k) in.logs.push_back(ops::log_map(detail_map(W, H, rng, 30.0f)));
  in.weights = {{0.7f}, {0.6f}};
  CHECK(max_rotation_deg(ops::blend_logs(runtime(), in, half).converted(fmap::Precision::f32),
                         ops::blend_logs_reference(in)) < 0.1);
}

TEST_CASE("the log ops refuse maps of the wrong shape naming what was expected") {
  const fmap::Map q(4, 4, 4), l(4, 4, 3), n(4, 4, 4), other(5, 4, 3);
  CHECK_THROWS_WITH_AS(ops::frame_carry_log(runtime(), q, n, n),
                       doctest::Contains("expected 4x4 with 3 channel(s)"), furrow::InputError);
  ops::BlendLogsInput in;
  in.logs = {l, other};
  in.weights = {{1.0f}, {1.0f}};
  CHECK_THROWS_AS(ops::blend_logs(runtime(), in), furrow::InputError);
  CHECK_THROWS_AS(ops::blend_logs_reference(in), furrow::InputError);
}
