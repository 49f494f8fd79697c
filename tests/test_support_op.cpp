// ops/support.hpp: supported_normals, the float4 (m n, m) that the blur takes (docs/method.md 2).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "furrow/error.hpp"
#include "furrow/graph/task_graph.hpp"
#include "furrow/map/map.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tile_chain.hpp"
#include "test_support.hpp"

namespace fmap = furrow::map;
namespace ops = furrow::ops;
using furrow::InputError;

namespace {

void set3(fmap::Map& m, int x, int y, float a, float b, float c) {
  m.set(x, y, 0, a);
  m.set(x, y, 1, b);
  m.set(x, y, 2, c);
}

bool texel_is_zero(const fmap::Map& m, int x, int y) {
  return m.get(x, y, 0) == 0.0f && m.get(x, y, 1) == 0.0f && m.get(x, y, 2) == 0.0f &&
         m.get(x, y, 3) == 0.0f;
}

int non_finite_values(const fmap::Map& m) {
  int bad = 0;
  for (std::size_t i = 0; i < m.value_count(); ++i) bad += std::isfinite(m.get(i)) ? 0 : 1;
  return bad;
}

}  // namespace

TEST_CASE("NaN, infinite and zero-length normals on the support are masked and counted") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  fmap::Map normals(6, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) set3(normals, x, y, 0.0f, 0.0f, 1.0f);
  set3(normals, 0, 0, nan, 0.0f, 1.0f);
  set3(normals, 1, 0, 0.0f, inf, 1.0f);
  set3(normals, 2, 0, 0.3f, 0.1f, -inf);
  set3(normals, 3, 0, 0.0f, 0.0f, 0.0f);
  set3(normals, 4, 0, 1e-8f, 0.0f, 0.0f);  // |n|^2 = 1e-16: zero-length for the op
  set3(normals, 5, 0, nan, nan, nan);
  set3(normals, 0, 1, 3e38f, 3e38f, 0.0f);  // overflows float in |n|^2 but not in double
  const auto out = ops::supported_normals(normals);
  CHECK(out.bad_count == 6);
  CHECK(non_finite_values(out.map) == 0);
  for (int x = 0; x < 6; ++x) CHECK(texel_is_zero(out.map, x, 0));
  CHECK(out.map.get(0, 1, 0) == doctest::Approx(std::sqrt(0.5)).epsilon(1e-5));
  CHECK(out.map.get(0, 1, 1) == doctest::Approx(std::sqrt(0.5)).epsilon(1e-5));
  CHECK(out.map.get(0, 1, 3) == 1.0f);
  for (int y = 1; y < 4; ++y)
    for (int x = 1; x < 6; ++x) {
      CHECK(out.map.get(x, y, 2) == 1.0f);
      CHECK(out.map.get(x, y, 3) == 1.0f);
    }
}

TEST_CASE("bad normals off the support are masked without being counted") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  fmap::Map normals(4, 1, 3), support(4, 1, 1);
  set3(normals, 0, 0, nan, 0.0f, 0.0f);   // off: not counted
  set3(normals, 1, 0, 0.0f, 0.0f, 0.0f);  // off: not counted
  set3(normals, 2, 0, nan, 1.0f, 0.0f);   // on: counted
  set3(normals, 3, 0, 0.0f, 2.0f, 0.0f);  // on: (0, 1, 0)
  support.set(2, 0, 0, 1.0f);
  support.set(3, 0, 0, 1.0f);
  const auto out = ops::supported_normals(normals, &support);
  CHECK(out.bad_count == 1);
  CHECK(non_finite_values(out.map) == 0);
  for (int x = 0; x < 3; ++x) CHECK(texel_is_zero(out.map, x, 0));
  CHECK(out.map.get(3, 0, 1) == 1.0f);
  CHECK(out.map.get(3, 0, 3) == 1.0f);
}

TEST_CASE("the support comes from the support map, else the validity mask, else every texel") {
  const int W = 9, H = 7;
  fmap::Map normals(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) set3(normals, x, y, 0.0f, 1.0f, 0.0f);
  SUBCASE("no mask and no support map: every texel is on") {
    const auto out = ops::supported_normals(normals);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) CHECK(out.map.get(x, y, 3) == 1.0f);
  }
  // A validity mask: the texels with (x + y) % 3 == 0 are invalid.
  auto& mask = normals.mask();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) mask[std::size_t(y * W + x)] = (x + y) % 3 == 0 ? 0 : 1;
  SUBCASE("the validity mask when no support map is given") {
    const auto out = ops::supported_normals(normals);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        CAPTURE(x);
        CAPTURE(y);
        const bool on = (x + y) % 3 != 0;
        CHECK(out.map.get(x, y, 3) == (on ? 1.0f : 0.0f));
        CHECK(out.map.get(x, y, 1) == (on ? 1.0f : 0.0f));
      }
    CHECK(out.bad_count == 0);
  }
  SUBCASE("an explicit support map wins over the mask; > 0.5 is on") {
    fmap::Map support(W, H, 1);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) support.set(x, y, 0, x < 4 ? 0.75f : (x == 4 ? 0.5f : 0.0f));
    const auto out = ops::supported_normals(normals, &support);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        CAPTURE(x);
        CAPTURE(y);
        const bool on = x < 4;  // 0.5 itself is off
        CHECK(out.map.get(x, y, 3) == (on ? 1.0f : 0.0f));
        CHECK(out.map.get(x, y, 1) == (on ? 1.0f : 0.0f));
      }
  }
}

TEST_CASE("normals of any length are renormalized, keeping their direction") {
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> len(0.05f, 20.0f);
  const int W = 31, H = 17;
  // 4-channel half normals: xyz is used, the fourth channel is not the support.
  fmap::Map normals(W, H, 4, fmap::Precision::f16);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float v[3] = {g(rng), g(rng), g(rng)};
      const float l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      const float s = len(rng) / l;
      set3(normals, x, y, s * v[0], s * v[1], s * v[2]);
      normals.set(x, y, 3, 0.0f);
    }
  const auto out = ops::supported_normals(normals);
  REQUIRE(out.map.channels() == 4);
  REQUIRE(out.map.precision() == fmap::Precision::f32);
  CHECK(out.bad_count == 0);
  double worst_len = 0, worst_dir = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double a[3] = {normals.get(x, y, 0), normals.get(x, y, 1), normals.get(x, y, 2)};
      const double b[3] = {out.map.get(x, y, 0), out.map.get(x, y, 1), out.map.get(x, y, 2)};
      const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
      worst_len = std::max(worst_len, std::fabs(lb - 1.0));
      for (int c = 0; c < 3; ++c) worst_dir = std::max(worst_dir, std::fabs(b[c] - a[c] / la));
      CHECK(out.map.get(x, y, 3) == 1.0f);
    }
  CHECK(worst_len < 1e-6);
  CHECK(worst_dir < 1e-6);
}

TEST_CASE("a support map of another size, or normals with fewer than 3 channels, are InputErrors") {
  const fmap::Map normals(8, 6, 3);
  const fmap::Map wider(9, 6, 1), taller(8, 7, 1);
  CHECK_THROWS_AS(ops::supported_normals(normals, &wider), InputError);
  CHECK_THROWS_AS(ops::supported_normals(normals, &taller), InputError);
  CHECK_THROWS_AS(ops::supported_normals(fmap::Map(8, 6, 2)), InputError);
  const fmap::Map same(8, 6, 1);
  CHECK(ops::supported_normals(normals, &same).map.width() == 8);
}

TEST_CASE("on a chain, supported_normals of (n, support) gives the host's within 1 ulp") {
  // Random normals (some long, some ~zero, a NaN, an infinity) with a support in the fourth
  // channel: the device op of the frame's N_0 against ops::supported_normals, in float and half
  // storage, in bands of a map.
  const int W = 37, H = 29;
  fmap::Map n4(W, H, 4), support(W, H, 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      set3(n4, x, y, u(rng), u(rng), u(rng));
      const float s = (x * 7 + y * 3) % 5 == 0 ? 0.0f : ((x + y) % 7 == 0 ? 0.4f : 1.0f);
      n4.set(x, y, 3, s);
      support.set(x, y, 0, s);
    }
  set3(n4, 3, 4, 1e-7f, 0.0f, 0.0f);
  set3(n4, 5, 6, std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);
  set3(n4, 8, 9, std::numeric_limits<float>::infinity(), 0.0f, 1.0f);
  n4.set(3, 4, 3, 1.0f);
  n4.set(5, 6, 3, 1.0f);
  n4.set(8, 9, 3, 1.0f);
  support.set(3, 4, 0, 1.0f);
  support.set(5, 6, 0, 1.0f);
  support.set(8, 9, 0, 1.0f);
  const fmap::Map want = ops::supported_normals(n4, &support).map;
  for (const auto storage : {fmap::Precision::f32, fmap::Precision::f16}) {
    ops::Numerics nu;
    nu.storage = storage;
    const fmap::Map in = n4.converted(storage);
    fmap::Map got(W, H, 4, storage);
    const ops::Target target(furrow::test::cpu_runtime());
    furrow::graph::TaskGraph g;
    for (int y0 = 0; y0 < H; y0 += 8) {
      const fmap::Rect band{0, y0, W, std::min(8, H - y0)};
      ops::TileChain chain(target, g, "band " + std::to_string(y0), nu);
      const auto a = chain.upload(in, band, 4, W);
      const auto out = chain.host_tile(got, band, 4, W);
      ops::supported_normals(chain, a, out);
      chain.download(out, got, band);
    }
    target.run(g);
    const fmap::Map expected =
        storage == fmap::Precision::f32
            ? want
            : ops::supported_normals(in.converted(fmap::Precision::f32), &support)
                  .map.converted(fmap::Precision::f16);
    double worst = 0;
    for (std::size_t i = 0; i < got.texel_count() * 4; ++i)
      worst = std::max(worst, double(std::abs(got.get(i) - expected.get(i))));
    CAPTURE(int(storage));
    CHECK(non_finite_values(got.converted(fmap::Precision::f32)) == 0);
    CHECK(texel_is_zero(got, 3, 4));
    CHECK(texel_is_zero(got, 5, 6));
    CHECK(texel_is_zero(got, 8, 9));
    // One float ulp near 1; one half ulp where the storage is half.
    CHECK(worst <= (storage == fmap::Precision::f32 ? 2.5e-7 : 1e-3));
  }
}
