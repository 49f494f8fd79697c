// ops/quaternion_ops.hpp: every elementwise op on the device against its CPU reference on
// random maps, and the analytic facts of docs/method.md 2 to 5 that the ops stand for.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/map.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "test_support.hpp"

namespace opencl = furrow::opencl;
namespace fmap = furrow::map;
namespace ops = furrow::ops;
using furrow::InputError;
using furrow::UsageError;
using ops::Quat;
using ops::Vec3;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

// 1x1, odd sizes, and sizes that are not multiples of the 16-texel tile used with them.
struct Size {
  int w, h;
};
const Size kSizes[] = {{1, 1}, {7, 5}, {37, 23}, {64, 17}};
const ops::Schedule kTiled{16, 64, 4};
const ops::Numerics kHalf{fmap::Precision::f16, ops::BlurAlgorithm::direct};

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (;;) {
    const Vec3 v{g(rng), g(rng), g(rng)};
    if (ops::length(v) > 1e-3f) return ops::normalize(v);
  }
}

// Uniform on the 3-sphere: both signs of w.
Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (;;) {
    const Quat q{g(rng), g(rng), g(rng), g(rng)};
    if (ops::dot(q, q) > 1e-6f) return ops::normalize(q);
  }
}

Quat axis_angle(Vec3 axis, float radians) {
  const Vec3 a = ops::normalize(axis);
  const float s = std::sin(0.5f * radians);
  return {s * a.x, s * a.y, s * a.z, std::cos(0.5f * radians)};
}

Quat quat_at(const fmap::Map& m, int x, int y) {
  return {m.get(x, y, 0), m.get(x, y, 1), m.get(x, y, 2), m.get(x, y, 3)};
}
Vec3 xyz_at(const fmap::Map& m, int x, int y) {
  return {m.get(x, y, 0), m.get(x, y, 1), m.get(x, y, 2)};
}
void put(fmap::Map& m, int x, int y, Quat q) {
  m.set(x, y, 0, q.x);
  m.set(x, y, 1, q.y);
  m.set(x, y, 2, q.z);
  m.set(x, y, 3, q.w);
}
void put(fmap::Map& m, int x, int y, Vec3 v, float w) {
  put(m, x, y, Quat{v.x, v.y, v.z, w});
}

fmap::Map quat_map(int w, int h, std::mt19937& rng) {
  fmap::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) put(m, x, y, random_quat(rng));
  return m;
}

fmap::Map constant_quat(int w, int h, Quat q) {
  fmap::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) put(m, x, y, q);
  return m;
}

fmap::Map constant_normal(int w, int h, Vec3 n, float c = 1.0f) {
  fmap::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) put(m, x, y, n, c);
  return m;
}

// Random unit normals with confidences: mostly on, some exactly 0, some negative, some exactly
// at 0.5 (the usual threshold), some just below it.
fmap::Map normal_map(int w, int h, std::mt19937& rng) {
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  fmap::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int p = pick(rng);
      const float c = p == 0 ? 0.0f : p == 1 ? -0.25f : p == 2 ? 0.5f : p == 3 ? 0.49f : u(rng);
      put(m, x, y, random_unit(rng), c);
    }
  return m;
}

fmap::Map random_scalar(int w, int h, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  fmap::Map m(w, h, 1);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, u(rng));
  return m;
}

using furrow::test::max_abs_diff;

// How far apart two rotations are, with q and -q the same: the largest component of a -+ b.
double rotation_gap(Quat a, Quat b) {
  const double plus = std::max(
      {std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z), std::fabs(a.w - b.w)});
  const double minus = std::max(
      {std::fabs(a.x + b.x), std::fabs(a.y + b.y), std::fabs(a.z + b.z), std::fabs(a.w + b.w)});
  return std::min(plus, minus);
}

double vec_gap(Vec3 a, Vec3 b) {
  return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
}

// Largest rotation_gap over every texel of two quaternion maps.
double max_rotation_gap(const fmap::Map& a, const fmap::Map& b) {
  double worst = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      worst = std::max(worst, rotation_gap(quat_at(a, x, y), quat_at(b, x, y)));
  return worst;
}

}  // namespace

TEST_CASE("the random test quaternions cover both signs of w") {
  std::mt19937 rng(1);
  int negative = 0;
  for (int i = 0; i < 200; ++i) negative += random_quat(rng).w < 0 ? 1 : 0;
  CHECK(negative > 50);
  CHECK(negative < 150);
}

TEST_CASE("build_detail on the device matches its reference on 1x1, odd and untiled sizes") {
  std::mt19937 rng(11);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    const fmap::Map n_s = normal_map(s.w, s.h, rng), n_prev = normal_map(s.w, s.h, rng);
    for (const float threshold : {0.5f, 0.0f}) {
      CAPTURE(threshold);
      const fmap::Map dev = ops::build_detail(runtime(), n_s, n_prev, threshold, {}, kTiled);
      const fmap::Map ref = ops::build_detail_reference(n_s, n_prev, threshold);
      REQUIRE(dev.channels() == 4);
      CHECK(dev.precision() == fmap::Precision::f32);
      CHECK(max_abs_diff(dev, ref) < 1e-5);
    }
  }
}

TEST_CASE("the detail quaternion rotates n_s onto n_{s-1}") {
  std::mt19937 rng(12);
  const int W = 37, H = 23;
  fmap::Map n_s(W, H, 4), n_prev(W, H, 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      put(n_s, x, y, random_unit(rng), 1.0f);
      put(n_prev, x, y, random_unit(rng), 1.0f);
    }
  const fmap::Map dev = ops::build_detail(runtime(), n_s, n_prev, 0.5f, {}, kTiled);
  const fmap::Map ref = ops::build_detail_reference(n_s, n_prev, 0.5f);
  double worst_dev = 0, worst_ref = 0, worst_unit = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Vec3 from = xyz_at(n_s, x, y), to = xyz_at(n_prev, x, y);
      worst_dev = std::max(worst_dev, vec_gap(ops::rotate(quat_at(dev, x, y), from), to));
      worst_ref = std::max(worst_ref, vec_gap(ops::rotate(quat_at(ref, x, y), from), to));
      const Quat q = quat_at(dev, x, y);
      worst_unit = std::max(worst_unit, std::fabs(double(ops::dot(q, q)) - 1.0));
      // The shortest arc: its axis is perpendicular to both normals.
      CHECK(std::fabs(ops::dot(Vec3{q.x, q.y, q.z}, from)) < 1e-5f);
    }
  CHECK(worst_dev < 1e-4);
  CHECK(worst_ref < 1e-4);
  CHECK(worst_unit < 1e-5);
}

TEST_CASE("antipodal normals get the deterministic half turn, the same on device and reference") {
  std::mt19937 rng(13);
  const int W = 6, H = 3;
  fmap::Map n_s(W, H, 4), n_prev(W, H, 4);
  const Vec3 fixed[] = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {0.6f, 0.0f, -0.8f}};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int i = y * W + x;
      const Vec3 n = i < 4 ? fixed[i] : random_unit(rng);
      put(n_s, x, y, n, 1.0f);
      put(n_prev, x, y, -1.0f * n, 1.0f);
    }
  const fmap::Map dev = ops::build_detail(runtime(), n_s, n_prev, 0.5f);
  const fmap::Map ref = ops::build_detail_reference(n_s, n_prev, 0.5f);
  CHECK(max_abs_diff(dev, ref) < 1e-6);
  // (0, 0, 1): least aligned axis e_x (ties to the first), axis normalize(z x x) = (0, 1, 0).
  CHECK(rotation_gap(quat_at(dev, 0, 0), Quat{0, 1, 0, 0}) < 1e-7);
  // (1, 0, 0): e_y, axis x x y = z.
  CHECK(rotation_gap(quat_at(dev, 1, 0), Quat{0, 0, 1, 0}) < 1e-7);
  // (0, -1, 0): e_x, axis (-y) x x = z.
  CHECK(rotation_gap(quat_at(dev, 2, 0), Quat{0, 0, 1, 0}) < 1e-7);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Quat q = quat_at(dev, x, y);
      CHECK(q.w == 0.0f);  // a half turn
      CHECK(vec_gap(ops::rotate(q, xyz_at(n_s, x, y)), xyz_at(n_prev, x, y)) < 1e-5);
    }
}

TEST_CASE(
    "a confidence below the threshold, or an off-support previous scale, gives the identity") {
  const Vec3 a = ops::normalize(Vec3{0.2f, 0.3f, 0.9f}), b{0, 0, 1};
  fmap::Map n_s(4, 1, 4), n_prev(4, 1, 4);
  put(n_s, 0, 0, a, 0.49f);  // below
  put(n_s, 1, 0, a, 0.5f);   // at the threshold: a detail
  put(n_s, 2, 0, a, 0.9f);   // on, but n_prev off
  put(n_s, 3, 0, a, 0.9f);   // on, n_prev barely on
  put(n_prev, 0, 0, b, 1.0f);
  put(n_prev, 1, 0, b, 1.0f);
  put(n_prev, 2, 0, b, 0.0f);
  put(n_prev, 3, 0, b, 0.01f);
  for (const auto& q : {ops::build_detail(runtime(), n_s, n_prev, 0.5f),
                        ops::build_detail_reference(n_s, n_prev, 0.5f)}) {
    const Quat id{};
    CHECK(rotation_gap(quat_at(q, 0, 0), id) == 0.0);
    CHECK(rotation_gap(quat_at(q, 2, 0), id) == 0.0);
    CHECK(rotation_gap(quat_at(q, 1, 0), ops::shortest_arc(a, b)) < 1e-6);
    CHECK(rotation_gap(quat_at(q, 3, 0), ops::shortest_arc(a, b)) < 1e-6);
    CHECK(ops::angle(quat_at(q, 1, 0)) > 0.3f);
  }
}

TEST_CASE("cancel on the device matches its reference in the object and frame forms") {
  std::mt19937 rng(21);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    const fmap::Map q_i = quat_map(s.w, s.h, rng), q_0 = quat_map(s.w, s.h, rng);
    const fmap::Map n_0 = normal_map(s.w, s.h, rng), n_i = normal_map(s.w, s.h, rng);
    CHECK(max_abs_diff(ops::cancel(runtime(), q_i, q_0, ops::CancelForm::object, nullptr, nullptr,
                                   {}, kTiled),
                       ops::cancel_reference(q_i, q_0, ops::CancelForm::object)) < 1e-5);
    CHECK(max_abs_diff(
              ops::cancel(runtime(), q_i, q_0, ops::CancelForm::frame, &n_0, &n_i, {}, kTiled),
              ops::cancel_reference(q_i, q_0, ops::CancelForm::frame, &n_0, &n_i)) < 1e-5);
  }
  // The object form is q_i conj(q_0), texel by texel.
  const fmap::Map q_i = quat_map(5, 4, rng), q_0 = quat_map(5, 4, rng);
  const fmap::Map dev = ops::cancel(runtime(), q_i, q_0, ops::CancelForm::object);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x)
      CHECK(rotation_gap(quat_at(dev, x, y),
                         ops::mul(quat_at(q_i, x, y), ops::conj(quat_at(q_0, x, y)))) < 1e-6);
}

TEST_CASE("the neutral cancelled with itself is the identity, in both forms") {
  std::mt19937 rng(22);
  const int W = 19, H = 11;
  const fmap::Map q_0 = quat_map(W, H, rng), n_0 = normal_map(W, H, rng);
  const fmap::Map object =
      ops::cancel(runtime(), q_0, q_0, ops::CancelForm::object, nullptr, nullptr, {}, kTiled);
  const fmap::Map frame =
      ops::cancel(runtime(), q_0, q_0, ops::CancelForm::frame, &n_0, &n_0, {}, kTiled);
  const fmap::Map identity = constant_quat(W, H, Quat{});
  CHECK(max_rotation_gap(object, identity) < 1e-6);
  CHECK(max_rotation_gap(frame, identity) < 1e-6);
  CHECK(max_rotation_gap(ops::cancel_reference(q_0, q_0, ops::CancelForm::frame, &n_0, &n_0),
                         identity) < 1e-6);
}

TEST_CASE(
    "the frame form cancels a neutral detail carried on a turned surface, where the object form "
    "leaves a residue") {
  const int W = 5, H = 3;
  const Vec3 z{0, 0, 1};
  const Quat turn = axis_angle(Vec3{1, 0, 0}, 30.0f * kDeg);
  const Vec3 n_i_dir = ops::rotate(turn, z);
  const Quat r = ops::shortest_arc(z, n_i_dir);
  REQUIRE(rotation_gap(r, turn) < 1e-6);  // the shortest arc z -> R_x(30) z is R_x(30)
  const Quat q0 = axis_angle(Vec3{0, 1, 0}, 10.0f * kDeg);
  const Quat qi = ops::mul(ops::mul(r, q0), ops::conj(r));  // the neutral's detail, carried
  const fmap::Map q_0 = constant_quat(W, H, q0), q_i = constant_quat(W, H, qi);
  const fmap::Map n_0 = constant_normal(W, H, z), n_i = constant_normal(W, H, n_i_dir);
  const fmap::Map frame = ops::cancel(runtime(), q_i, q_0, ops::CancelForm::frame, &n_0, &n_i);
  const fmap::Map object = ops::cancel(runtime(), q_i, q_0, ops::CancelForm::object);
  CHECK(max_abs_diff(frame, ops::cancel_reference(q_i, q_0, ops::CancelForm::frame, &n_0, &n_i)) <
        1e-6);
  CHECK(max_abs_diff(object, ops::cancel_reference(q_i, q_0, ops::CancelForm::object)) < 1e-6);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      CHECK(ops::angle(quat_at(frame, x, y)) < 1e-4f);
      CHECK(ops::angle(quat_at(object, x, y)) > 1.0f * kDeg);
    }
  // Off the support (n_i.w = 0) the frame form falls back to the object form.
  const fmap::Map n_off = constant_normal(W, H, n_i_dir, 0.0f);
  CHECK(max_abs_diff(ops::cancel(runtime(), q_i, q_0, ops::CancelForm::frame, &n_0, &n_off),
                     object) < 1e-6);
}

TEST_CASE(
    "frame_carry on the device matches its reference and carries a detail into the target frame") {
  std::mt19937 rng(31);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    const fmap::Map q = quat_map(s.w, s.h, rng);
    const fmap::Map from = normal_map(s.w, s.h, rng), to = normal_map(s.w, s.h, rng);
    const fmap::Map dev = ops::frame_carry(runtime(), q, from, to, {}, kTiled);
    CHECK(max_abs_diff(dev, ops::frame_carry_reference(q, from, to)) < 1e-5);
    for (int y = 0; y < s.h; ++y)
      for (int x = 0; x < s.w; ++x) {
        CAPTURE(x);
        CAPTURE(y);
        const Quat v = quat_at(q, x, y), carried = quat_at(dev, x, y);
        if (from.get(x, y, 3) > 0 && to.get(x, y, 3) > 0) {
          // r q conj(r): what q does to n_from, the carried detail does to n_to (= r n_from).
          const Vec3 nf = xyz_at(from, x, y), nt = xyz_at(to, x, y);
          const Quat r = ops::shortest_arc(nf, nt);
          CHECK(rotation_gap(carried, ops::mul(ops::mul(r, v), ops::conj(r))) < 1e-5);
          CHECK(vec_gap(ops::rotate(carried, nt), ops::rotate(r, ops::rotate(v, nf))) < 1e-4);
          CHECK(ops::angle(carried) == doctest::Approx(ops::angle(v)).epsilon(1e-3));
        } else {
          CHECK(rotation_gap(carried, v) == 0.0);  // off either support: untouched
        }
      }
  }
}

TEST_CASE("a detail carried between equal frames is unchanged") {
  std::mt19937 rng(32);
  const fmap::Map q = quat_map(9, 7, rng), n = normal_map(9, 7, rng);
  CHECK(max_abs_diff(ops::frame_carry(runtime(), q, n, n), q) < 1e-6);
}

TEST_CASE(
    "compose on the device matches its reference, and compose({q1, q2}) is q1 q2 with q2 applied "
    "first") {
  std::mt19937 rng(41);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    const std::vector<fmap::Map> scales{quat_map(s.w, s.h, rng), quat_map(s.w, s.h, rng),
                                        quat_map(s.w, s.h, rng)};
    CHECK(max_abs_diff(ops::compose(runtime(), scales, {}, kTiled),
                       ops::compose_reference(scales)) < 1e-5);
    CHECK(max_abs_diff(ops::compose(runtime(), {scales[1]}, {}, kTiled), scales[1]) == 0.0);
  }
  const int W = 3, H = 2;
  const Quat q1 = axis_angle(Vec3{1, 0, 0}, 90.0f * kDeg);  // finest
  const Quat q2 = axis_angle(Vec3{0, 1, 0}, 90.0f * kDeg);  // coarser: applied first
  const fmap::Map Q = ops::compose(runtime(), {constant_quat(W, H, q1), constant_quat(W, H, q2)});
  CHECK(rotation_gap(quat_at(Q, 2, 1), ops::mul(q1, q2)) < 1e-6);
  CHECK(rotation_gap(quat_at(Q, 2, 1), ops::mul(q2, q1)) > 0.1);  // the order matters
  // R_y(90) takes z to x, which R_x(90) keeps; the other order would give -y.
  const fmap::Map out = ops::apply(runtime(), constant_normal(W, H, Vec3{0, 0, 1}), Q);
  CHECK(vec_gap(xyz_at(out, 1, 1), Vec3{1, 0, 0}) < 1e-6);
}

TEST_CASE("blend on the device matches its reference, log and nlerp, with and without regions") {
  std::mt19937 rng(51);
  std::uniform_real_distribution<float> u(0.0f, 1.2f);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    ops::BlendInput in;
    for (int k = 0; k < 3; ++k) in.details.push_back(quat_map(s.w, s.h, rng));
    for (const auto mode : {ops::BlendMode::log, ops::BlendMode::nlerp}) {
      CAPTURE(ops::to_string(mode));
      in.mode = mode;
      in.regions.clear();
      in.weights = {{0.3f}, {0.9f}, {0.25f}};
      CHECK(max_abs_diff(ops::blend(runtime(), in, {}, kTiled), ops::blend_reference(in)) < 1e-5);
      in.regions = {random_scalar(s.w, s.h, rng, 0.0f, 1.0f),
                    random_scalar(s.w, s.h, rng, 0.0f, 1.0f)};
      in.weights.clear();
      for (int k = 0; k < 3; ++k) in.weights.push_back({u(rng), u(rng)});
      CHECK(max_abs_diff(ops::blend(runtime(), in, {}, kTiled), ops::blend_reference(in)) < 1e-5);
    }
  }
}

TEST_CASE("the schedule does not change an elementwise op beyond float rounding") {
  std::mt19937 rng(52);
  ops::BlendInput in;
  const int W = 37, H = 23;
  for (int k = 0; k < 2; ++k) in.details.push_back(quat_map(W, H, rng));
  in.regions = {random_scalar(W, H, rng, 0.0f, 1.0f)};
  in.weights = {{0.7f}, {1.1f}};
  const fmap::Map base = ops::blend(runtime(), in, {}, ops::Schedule{4096, 0, 1});
  CHECK(max_abs_diff(base, ops::blend_reference(in)) < 1e-5);
  for (const int tile : {16, 2048})
    for (const int wg : {0, 16, 64})
      for (const int tpi : {1, 4, 16}) {
        CAPTURE(tile);
        CAPTURE(wg);
        CAPTURE(tpi);
        CHECK(max_abs_diff(ops::blend(runtime(), in, {}, ops::Schedule{tile, wg, tpi}), base) <=
              1e-6);
      }
}

TEST_CASE("blend weights (1, 0) give the first key in both modes") {
  std::mt19937 rng(53);
  const int W = 13, H = 9;
  ops::BlendInput in;
  in.details = {quat_map(W, H, rng), quat_map(W, H, rng)};
  in.weights = {{1.0f}, {0.0f}};
  for (const auto mode : {ops::BlendMode::log, ops::BlendMode::nlerp}) {
    CAPTURE(ops::to_string(mode));
    in.mode = mode;
    CHECK(max_rotation_gap(ops::blend(runtime(), in, {}, kTiled), in.details[0]) < 1e-5);
    CHECK(max_rotation_gap(ops::blend_reference(in), in.details[0]) < 1e-5);
  }
}

TEST_CASE("blending q and -q at (0.5, 0.5) gives q, not a degenerate quaternion") {
  const Quat qs[] = {axis_angle(Vec3{1, 2, 3}, 50.0f * kDeg),
                     axis_angle(Vec3{-1, 0, 2}, 150.0f * kDeg),
                     axis_angle(Vec3{0, 1, 0}, 200.0f * kDeg)};  // w < 0
  for (const Quat q : qs) {
    ops::BlendInput in;
    in.details = {constant_quat(2, 2, q), constant_quat(2, 2, Quat{-q.x, -q.y, -q.z, -q.w})};
    in.weights = {{0.5f}, {0.5f}};
    for (const auto mode : {ops::BlendMode::log, ops::BlendMode::nlerp}) {
      CAPTURE(ops::to_string(mode));
      in.mode = mode;
      const Quat dev = quat_at(ops::blend(runtime(), in), 1, 1);
      CHECK(rotation_gap(dev, q) < 1e-5);
      CHECK(std::fabs(ops::dot(dev, dev) - 1.0f) < 1e-5f);
      CHECK(rotation_gap(quat_at(ops::blend_reference(in), 1, 1), q) < 1e-5);
    }
  }
}

TEST_CASE(
    "log blending gives two regions' expressions their full angles at weights (1, 1), where nlerp "
    "halves them") {
  const int W = 8, H = 4;
  const float theta = 40.0f * kDeg;
  const Quat qa = axis_angle(Vec3{1, 0, 0}, theta), qb = axis_angle(Vec3{0, 1, 1}, theta);
  // Region A is the left half, B the right; expression 1 turns A only, expression 2 B only.
  fmap::Map region_a(W, H, 1), region_b(W, H, 1), e1(W, H, 4), e2(W, H, 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool left = x < W / 2;
      region_a.set(x, y, 0, left ? 1.0f : 0.0f);
      region_b.set(x, y, 0, left ? 0.0f : 1.0f);
      put(e1, x, y, left ? qa : Quat{});
      put(e2, x, y, left ? Quat{} : qb);
    }
  ops::BlendInput in;
  in.details = {e1, e2};
  in.regions = {region_a, region_b};
  // Additive weights, every expression at 1 in every region (brows at 1 and a smile at 1).
  in.weights = {{1.0f, 1.0f}, {1.0f, 1.0f}};
  in.mode = ops::BlendMode::log;
  const fmap::Map log_dev = ops::blend(runtime(), in);
  CHECK(max_abs_diff(log_dev, ops::blend_reference(in)) < 1e-6);
  in.mode = ops::BlendMode::nlerp;
  const fmap::Map nlerp_dev = ops::blend(runtime(), in);
  CHECK(max_abs_diff(nlerp_dev, ops::blend_reference(in)) < 1e-6);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Quat want = x < W / 2 ? qa : qb;
      CHECK(rotation_gap(quat_at(log_dev, x, y), want) < 1e-6);
      CHECK(ops::angle(quat_at(log_dev, x, y)) == doctest::Approx(theta).epsilon(1e-5));
      CHECK(ops::angle(quat_at(nlerp_dev, x, y)) == doctest::Approx(theta / 2).epsilon(1e-5));
    }
  // Per-region weights: each expression only in its own region gives the same full angles.
  in.weights = {{1.0f, 0.0f}, {0.0f, 1.0f}};
  in.mode = ops::BlendMode::log;
  const fmap::Map own = ops::blend(runtime(), in);
  CHECK(max_rotation_gap(own, log_dev) < 1e-6);
  // And expression 1 only in region B: no rotation anywhere (A gets 0, B's q_1 is the identity).
  in.weights = {{0.0f, 1.0f}, {0.0f, 0.0f}};
  CHECK(max_rotation_gap(ops::blend(runtime(), in), constant_quat(W, H, Quat{})) < 1e-7);
}

TEST_CASE(
    "gain on the device matches its reference, and gains 0, 1, 2 give the identity, q and the "
    "doubled angle") {
  std::mt19937 rng(61);
  for (const Size s : kSizes) {
    const fmap::Map q = quat_map(s.w, s.h, rng);
    for (const float g : {0.0f, 0.5f, 1.0f, 2.0f, -1.0f, 3.7f}) {
      CAPTURE(s.w);
      CAPTURE(s.h);
      CAPTURE(g);
      CHECK(max_abs_diff(ops::gain(runtime(), q, g, {}, kTiled), ops::gain_reference(q, g)) < 1e-5);
    }
  }
  // Angles below 90 degrees, half of them stored with w < 0.
  const int W = 17, H = 5;
  std::uniform_real_distribution<float> ang(0.05f, 1.5f);
  fmap::Map q(W, H, 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      Quat v = axis_angle(random_unit(rng), ang(rng));
      if ((x + y) % 2) v = Quat{-v.x, -v.y, -v.z, -v.w};
      put(q, x, y, v);
    }
  const fmap::Map g0 = ops::gain(runtime(), q, 0.0f, {}, kTiled);
  const fmap::Map g1 = ops::gain(runtime(), q, 1.0f, {}, kTiled);
  const fmap::Map g2 = ops::gain(runtime(), q, 2.0f, {}, kTiled);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Quat v = quat_at(q, x, y), a = quat_at(g0, x, y), b = quat_at(g2, x, y);
      CHECK(a.x == 0.0f);
      CHECK(a.y == 0.0f);
      CHECK(a.z == 0.0f);
      CHECK(a.w == 1.0f);
      CHECK(rotation_gap(quat_at(g1, x, y), v) < 1e-6);
      CHECK(ops::angle(b) == doctest::Approx(2.0f * ops::angle(v)).epsilon(1e-4));
      CHECK(rotation_gap(b, ops::mul(v, v)) < 1e-5);  // same axis
    }
  // Pore-sized details: angles from 0.05 degrees up keep their axis and scale with the gain.
  fmap::Map small(W, 1, 4);
  for (int x = 0; x < W; ++x) put(small, x, 0, axis_angle(random_unit(rng), 1e-3f * float(x + 1)));
  for (const float g : {0.5f, 2.0f}) {
    CAPTURE(g);
    const fmap::Map dev = ops::gain(runtime(), small, g, {}, kTiled);
    CHECK(max_abs_diff(dev, ops::gain_reference(small, g)) < 1e-6);
    for (int x = 0; x < W; ++x) {
      CAPTURE(x);
      const Quat v = quat_at(small, x, 0), b = quat_at(dev, x, 0);
      CHECK(std::fabs(ops::angle(b) - g * ops::angle(v)) < 1e-3f * ops::angle(v));
      CHECK(rotation_gap(ops::power(b, 1.0f / g), v) < 1e-6);
    }
  }
}

TEST_CASE("apply on the device matches its reference, with and without a transfer weight map") {
  std::mt19937 rng(71);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    const fmap::Map n = normal_map(s.w, s.h, rng), Q = quat_map(s.w, s.h, rng);
    const fmap::Map t = random_scalar(s.w, s.h, rng, 0.0f, 1.0f);
    CHECK(max_abs_diff(ops::apply(runtime(), n, Q, nullptr, {}, kTiled),
                       ops::apply_reference(n, Q)) < 1e-5);
    CHECK(max_abs_diff(ops::apply(runtime(), n, Q, &t, {}, kTiled),
                       ops::apply_reference(n, Q, &t)) < 1e-5);
  }
}

TEST_CASE("apply: t = 0 leaves normals, t = 1 rotates by Q, t = 1/2 by half of it") {
  const int W = 6, H = 5;
  const Quat Q = axis_angle(Vec3{0, 1, 0}, 90.0f * kDeg);
  const fmap::Map n = constant_normal(W, H, Vec3{0, 0, 1}), q = constant_quat(W, H, Q);
  fmap::Map t(W, H, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) t.set(x, y, 0, x < 2 ? 0.0f : (x < 4 ? 1.0f : 0.5f));
  const fmap::Map dev = ops::apply(runtime(), n, q, &t);
  CHECK(max_abs_diff(dev, ops::apply_reference(n, q, &t)) < 1e-6);
  const float h = std::sqrt(0.5f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      CAPTURE(x);
      const Vec3 want = x < 2 ? Vec3{0, 0, 1} : (x < 4 ? Vec3{1, 0, 0} : Vec3{h, 0, h});
      CHECK(vec_gap(xyz_at(dev, x, y), want) < 1e-6);
      CHECK(dev.get(x, y, 3) == 1.0f);
    }
  // No t: t = 1 everywhere.
  CHECK(vec_gap(xyz_at(ops::apply(runtime(), n, q), 5, 4), Vec3{1, 0, 0}) < 1e-6);
}

TEST_CASE("apply leaves off-support texels untouched and keeps 3-channel normals 3-channel") {
  std::mt19937 rng(72);
  const int W = 37, H = 23;
  const fmap::Map Q = quat_map(W, H, rng);
  fmap::Map n(W, H, 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int k = (x + 3 * y) % 4;  // 0: off (0), 1: off (negative), else on
      if (k < 2)
        put(n, x, y, Vec3{0.3f, -0.4f, 0.5f}, k == 0 ? 0.0f : -1.0f);
      else
        put(n, x, y, random_unit(rng), 0.8f);
    }
  const fmap::Map dev = ops::apply(runtime(), n, Q, nullptr, {}, kTiled);
  CHECK(max_abs_diff(dev, ops::apply_reference(n, Q)) < 1e-5);
  int off = 0, on_moved = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int k = (x + 3 * y) % 4;
      CHECK(dev.get(x, y, 3) == n.get(x, y, 3));  // the support is copied
      if (k < 2) {
        ++off;
        CHECK(vec_gap(xyz_at(dev, x, y), xyz_at(n, x, y)) == 0.0);
      } else {
        on_moved += vec_gap(xyz_at(dev, x, y), xyz_at(n, x, y)) > 1e-3 ? 1 : 0;
        CHECK(vec_gap(xyz_at(dev, x, y), ops::rotate(quat_at(Q, x, y), xyz_at(n, x, y))) < 1e-5);
      }
    }
  CHECK(off > 100);
  CHECK(on_moved > 200);
  // 3 channels in, 3 out: every texel on the support.
  fmap::Map n3(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Vec3 v = random_unit(rng);
      n3.set(x, y, 0, v.x);
      n3.set(x, y, 1, v.y);
      n3.set(x, y, 2, v.z);
    }
  const fmap::Map dev3 = ops::apply(runtime(), n3, Q, nullptr, {}, kTiled);
  REQUIRE(dev3.channels() == 3);
  const fmap::Map ref3 = ops::apply_reference(n3, Q);
  REQUIRE(ref3.channels() == 3);
  CHECK(max_abs_diff(dev3, ref3) < 1e-5);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      CHECK(vec_gap(xyz_at(dev3, x, y), ops::rotate(quat_at(Q, x, y), xyz_at(n3, x, y))) < 1e-5);
}

TEST_CASE("weighted_rotation is what apply turns by: Q^t on the support, canonical, else zero") {
  std::mt19937 rng(73);
  for (const Size s : kSizes) {
    CAPTURE(s.w);
    CAPTURE(s.h);
    fmap::Map n(s.w, s.h, 4);
    for (int y = 0; y < s.h; ++y)
      for (int x = 0; x < s.w; ++x)
        put(n, x, y, random_unit(rng), (x + 2 * y) % 5 == 0 ? 0.0f : 1.0f);
    fmap::Map Q = quat_map(s.w, s.h, rng);
    for (int y = 0; y < s.h; ++y)  // both signs of the same rotations
      for (int x = 0; x < s.w; x += 2) {
        const Quat q = quat_at(Q, x, y);
        put(Q, x, y, Quat{-q.x, -q.y, -q.z, -q.w});
      }
    const fmap::Map t = random_scalar(s.w, s.h, rng, 0.0f, 1.0f);
    for (const fmap::Map* tw : {static_cast<const fmap::Map*>(nullptr), &t}) {
      const fmap::Map dev = ops::weighted_rotation(runtime(), n, Q, tw, {}, kTiled);
      const fmap::Map ref = ops::weighted_rotation_reference(n, Q, tw);
      CHECK(max_abs_diff(dev, ref) < 1e-6);
      const fmap::Map applied = ops::apply(runtime(), n, Q, tw, {}, kTiled);
      double worst = 0;
      int off = 0;
      for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x) {
          const Quat r = quat_at(dev, x, y);
          CHECK(r.w >= 0.0f);
          if (n.get(x, y, 3) <= 0.0f) {
            ++off;
            CHECK((r.x == 0.0f && r.y == 0.0f && r.z == 0.0f && r.w == 0.0f));
          }
          // Turning the normal by it is apply, bit for bit.
          const Vec3 turned =
              n.get(x, y, 3) > 0.0f ? ops::rotate(r, xyz_at(n, x, y)) : xyz_at(n, x, y);
          worst = std::max(worst, double(vec_gap(turned, xyz_at(applied, x, y))));
        }
      CHECK(worst < 1e-6);
      CHECK(off > 0);
    }
  }
}

TEST_CASE("half storage keeps every elementwise op within half rounding of its reference") {
  std::mt19937 rng(81);
  const int W = 37, H = 23;
  auto half = [](const fmap::Map& m) { return m.converted(fmap::Precision::f16); };
  const fmap::Map n_s = half(normal_map(W, H, rng)), n_prev = half(normal_map(W, H, rng));
  const fmap::Map q_i = half(quat_map(W, H, rng)), q_0 = half(quat_map(W, H, rng));
  const fmap::Map t = half(random_scalar(W, H, rng, 0.0f, 1.0f));
  const double tol = 2e-3;
  auto check = [&](const fmap::Map& dev, const fmap::Map& ref) {
    CHECK(dev.precision() == fmap::Precision::f16);
    CHECK(max_abs_diff(dev.converted(fmap::Precision::f32), ref) < tol);
  };
  check(ops::build_detail(runtime(), n_s, n_prev, 0.5f, kHalf, kTiled),
        ops::build_detail_reference(n_s, n_prev, 0.5f));
  check(ops::cancel(runtime(), q_i, q_0, ops::CancelForm::object, nullptr, nullptr, kHalf, kTiled),
        ops::cancel_reference(q_i, q_0, ops::CancelForm::object));
  check(ops::cancel(runtime(), q_i, q_0, ops::CancelForm::frame, &n_s, &n_prev, kHalf, kTiled),
        ops::cancel_reference(q_i, q_0, ops::CancelForm::frame, &n_s, &n_prev));
  check(ops::frame_carry(runtime(), q_i, n_s, n_prev, kHalf, kTiled),
        ops::frame_carry_reference(q_i, n_s, n_prev));
  check(ops::compose(runtime(), {q_i, q_0}, kHalf, kTiled), ops::compose_reference({q_i, q_0}));
  ops::BlendInput in;
  in.details = {q_i, q_0};
  in.regions = {t};
  in.weights = {{0.8f}, {0.6f}};
  check(ops::blend(runtime(), in, kHalf, kTiled), ops::blend_reference(in));
  check(ops::gain(runtime(), q_i, 0.7f, kHalf, kTiled), ops::gain_reference(q_i, 0.7f));
  check(ops::apply(runtime(), n_s, q_i, &t, kHalf, kTiled), ops::apply_reference(n_s, q_i, &t));
  check(ops::weighted_rotation(runtime(), n_s, q_i, &t, kHalf, kTiled),
        ops::weighted_rotation_reference(n_s, q_i, &t));
  // Float inputs with half storage are converted first: the same result as half inputs.
  const fmap::Map qf = q_i.converted(fmap::Precision::f32);
  CHECK(max_abs_diff(ops::gain(runtime(), qf, 0.7f, kHalf, kTiled),
                     ops::gain(runtime(), q_i, 0.7f, kHalf, kTiled)) == 0.0);
}

TEST_CASE("shape mismatches are InputErrors") {
  const fmap::Map q(8, 6, 4), q_wide(9, 6, 4), q3(8, 6, 3), s1(8, 6, 1), s1_tall(8, 7, 1);
  opencl::Runtime& rt = runtime();
  CHECK_THROWS_AS(ops::build_detail(rt, q, q_wide, 0.5f), InputError);
  CHECK_THROWS_AS(ops::build_detail(rt, q3, q3, 0.5f), InputError);
  CHECK_THROWS_AS(ops::build_detail_reference(q, q_wide, 0.5f), InputError);
  CHECK_THROWS_AS(ops::cancel(rt, q, q_wide, ops::CancelForm::object), InputError);
  CHECK_THROWS_AS(ops::cancel(rt, q, q3, ops::CancelForm::object), InputError);
  CHECK_THROWS_AS(ops::cancel(rt, q, q, ops::CancelForm::frame, &q, &q_wide), InputError);
  CHECK_THROWS_AS(ops::cancel_reference(q, q_wide, ops::CancelForm::object), InputError);
  CHECK_THROWS_AS(ops::frame_carry(rt, q, q, q_wide), InputError);
  CHECK_THROWS_AS(ops::frame_carry(rt, q3, q, q), InputError);
  CHECK_THROWS_AS(ops::frame_carry_reference(q, q_wide, q), InputError);
  CHECK_THROWS_AS(ops::compose(rt, {q, q_wide}), InputError);
  CHECK_THROWS_AS(ops::compose(rt, {q, q3}), InputError);
  CHECK_THROWS_AS(ops::gain(rt, q3, 2.0f), InputError);
  CHECK_THROWS_AS(ops::apply(rt, q, q_wide), InputError);
  CHECK_THROWS_AS(ops::apply(rt, q, q, &s1_tall), InputError);
  CHECK_THROWS_AS(ops::apply(rt, q, q, &q), InputError);  // t must have 1 channel
  CHECK_THROWS_AS(ops::apply(rt, fmap::Map(8, 6, 2), q), InputError);
  CHECK_THROWS_AS(ops::apply_reference(q, q_wide), InputError);
  ops::BlendInput in;
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);  // no details
  in.details = {q, q};
  in.weights = {{1.0f}};
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);  // one row for two details
  in.weights = {{1.0f}, {1.0f, 0.0f}};
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);  // a row too long for no regions
  in.weights = {{1.0f}, {1.0f}};
  in.details = {q, q_wide};
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);
  CHECK_THROWS_AS(ops::blend_reference(in), InputError);
  in.details = {q, q};
  in.regions = {s1_tall};
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);
  in.regions = {q};
  CHECK_THROWS_AS(ops::blend(rt, in), InputError);  // regions have 1 channel
  in.regions = {s1};
  CHECK(ops::blend(rt, in).width() == 8);
}

TEST_CASE("the CPU references reject the shapes that the device ops reject") {
  const fmap::Map q(8, 6, 4), q_wide(9, 6, 4), q3(8, 6, 3);
  CHECK_THROWS_AS(ops::build_detail_reference(q3, q, 0.5f), InputError);
  CHECK_THROWS_AS(ops::cancel_reference(q3, q, ops::CancelForm::object), InputError);
  CHECK_THROWS_AS(ops::cancel_reference(q, q, ops::CancelForm::frame, &q, &q_wide), InputError);
  CHECK_THROWS_AS(ops::cancel_reference(q, q, ops::CancelForm::frame, &q3, &q), InputError);
  CHECK_THROWS_AS(ops::frame_carry_reference(q3, q, q), InputError);
  CHECK_THROWS_AS(ops::compose_reference({q, q_wide}), InputError);
  CHECK_THROWS_AS(ops::compose_reference({q, q3}), InputError);
  CHECK_THROWS_AS(ops::gain_reference(q3, 2.0f), InputError);
}

TEST_CASE("cancel forms and blend modes print and parse, and unknown names are UsageErrors") {
  for (const auto f : {ops::CancelForm::object, ops::CancelForm::frame})
    CHECK(ops::parse_cancel_form(ops::to_string(f)) == f);
  for (const auto m : {ops::BlendMode::log, ops::BlendMode::nlerp})
    CHECK(ops::parse_blend_mode(ops::to_string(m)) == m);
  CHECK_THROWS_AS(ops::parse_cancel_form("objects"), UsageError);
  CHECK_THROWS_AS(ops::parse_blend_mode("slerp"), UsageError);
}
