// ops/blur.hpp: the support-masked separable Gaussian blur (docs/method.md 2), on the
// device against blur_reference, and the reference against an independent 2D sum.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/map.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/support.hpp"
#include "test_support.hpp"

namespace opencl = furrow::opencl;
namespace fmap = furrow::map;
namespace ops = furrow::ops;
using furrow::InputError;
using furrow::UsageError;

namespace {

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

// The float4 (m n, m) of docs/method.md 2: unit normals in the upper hemisphere (so that a
// blurred normal keeps a length well away from zero), support on with probability p_on.
fmap::Map random_supported(int w, int h, unsigned seed, double p_on = 0.8) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::bernoulli_distribution on(p_on);
  fmap::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v[3];
      float l = 0;
      do {
        for (float& c : v) c = g(rng);
        v[2] = std::fabs(v[2]);
        l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      } while (l < 1e-3f);
      const float s = on(rng) ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c) m.set(x, y, c, s * v[c] / l);
      m.set(x, y, 3, s);
    }
  return m;
}

using furrow::test::max_abs_diff;

// The blur written as the 2D sum it stands for, in double: B(x, y) = sum_ij g_i g_j in(x+i,
// y+j), g_k = exp(-k^2 / 2 sigma^2) / sum, |k| <= ceil(3 sigma), outside the map zero.
fmap::Map direct_2d(const fmap::Map& in, double sigma) {
  const int r = int(std::ceil(3.0 * sigma));
  std::vector<double> g(std::size_t(2 * r + 1));
  double sum = 0;
  for (int k = -r; k <= r; ++k)
    sum += g[std::size_t(k + r)] = std::exp(-k * k / (2 * sigma * sigma));
  for (double& v : g) v /= sum;
  fmap::Map out(in.width(), in.height(), 4);
  for (int y = 0; y < in.height(); ++y)
    for (int x = 0; x < in.width(); ++x)
      for (int c = 0; c < 4; ++c) {
        double acc = 0;
        for (int j = -r; j <= r; ++j)
          for (int i = -r; i <= r; ++i) {
            const int xx = x + i, yy = y + j;
            if (xx < 0 || yy < 0 || xx >= in.width() || yy >= in.height()) continue;
            acc += g[std::size_t(i + r)] * g[std::size_t(j + r)] * in.get(xx, yy, c);
          }
        out.set(x, y, c, float(acc));
      }
  return out;
}

}  // namespace

TEST_CASE("gaussian_weights have 2 ceil(3 sigma) + 1 symmetric taps, peaked, summing to 1") {
  for (const float sigma : {0.1f, 0.5f, 1.0f, 1.1f, 2.5f, 4.0f, 7.3f}) {
    CAPTURE(sigma);
    const int r = int(std::ceil(3.0f * sigma));
    CHECK(ops::blur_radius(sigma) == r);
    const auto w = ops::gaussian_weights(sigma);
    REQUIRE(w.size() == std::size_t(2 * r + 1));
    double sum = 0;
    for (const float v : w) sum += v;
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-6));
    for (int k = 1; k <= r; ++k) {
      CHECK(w[std::size_t(r + k)] == w[std::size_t(r - k)]);
      CHECK(w[std::size_t(r + k)] < w[std::size_t(r + k - 1)]);
      // exp(-k^2 / 2 sigma^2) relative to the centre tap.
      CHECK(w[std::size_t(r + k)] / w[std::size_t(r)] ==
            doctest::Approx(std::exp(-double(k) * k / (2.0 * sigma * sigma))).epsilon(1e-5));
    }
  }
  CHECK(ops::blur_radius(1.0f) == 3);
  CHECK(ops::blur_radius(2.5f) == 8);
  CHECK(ops::gaussian_weights(4.0f).size() == 25u);
}

TEST_CASE("a sigma outside 0 < sigma <= 512 is a UsageError") {
  const fmap::Map in = random_supported(8, 8, 1);
  for (const float bad : {0.0f, -1.0f, 513.0f, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity()}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(ops::blur_radius(bad), UsageError);
    CHECK_THROWS_AS(ops::gaussian_weights(bad), UsageError);
    CHECK_THROWS_AS(ops::blur_reference(in, bad, true), UsageError);
    CHECK_THROWS_AS(ops::blur(runtime(), in, bad, true), UsageError);
  }
  CHECK(ops::blur_radius(512.0f) == 1536);
}

TEST_CASE("the blur takes only 4-channel maps and a valid schedule") {
  const fmap::Map three(8, 8, 3);
  CHECK_THROWS_AS(ops::blur_reference(three, 1.0f, true), InputError);
  CHECK_THROWS_AS(ops::blur(runtime(), three, 1.0f, true), InputError);
  const fmap::Map in = random_supported(8, 8, 2);
  CHECK_THROWS_AS(ops::blur(runtime(), in, 1.0f, true, {}, ops::Schedule{8, 64, 4}), UsageError);
  CHECK_THROWS_AS(ops::blur(runtime(), in, 1.0f, true, {}, ops::Schedule{16, 64, 3}), UsageError);
}

TEST_CASE("blur_reference is the separable form of the 2D Gaussian sum, zero outside the map") {
  const fmap::Map in = random_supported(23, 19, 3);
  for (const float sigma : {1.0f, 2.5f}) {
    CAPTURE(sigma);
    const fmap::Map ref = ops::blur_reference(in, sigma, false);
    CHECK(ref.precision() == fmap::Precision::f32);
    CHECK(max_abs_diff(ref, direct_2d(in, sigma)) < 1e-6);
  }
}

TEST_CASE("the device blur matches blur_reference for sigma 1, 2.5 and 4, normalized or not") {
  const fmap::Map in = random_supported(61, 47, 4);
  for (const float sigma : {1.0f, 2.5f, 4.0f})
    for (const bool normalize : {false, true}) {
      CAPTURE(sigma);
      CAPTURE(normalize);
      const fmap::Map dev =
          ops::blur(runtime(), in, sigma, normalize, {}, ops::Schedule{32, 16, 4});
      CHECK(dev.precision() == fmap::Precision::f32);
      CHECK(max_abs_diff(dev, ops::blur_reference(in, sigma, normalize)) < 1e-5);
    }
}

TEST_CASE("a constant surface stays constant, its confidence 1 inside and less only at the edges") {
  const int W = 40, H = 33;
  const float n[3] = {0.48f, -0.6f, 0.64f};  // unit
  fmap::Map in(W, H, 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c) in.set(x, y, c, n[c]);
      in.set(x, y, 3, 1.0f);
    }
  const float sigma = 2.5f;
  const int r = ops::blur_radius(sigma);
  const fmap::Map dev = ops::blur(runtime(), in, sigma, true, {}, ops::Schedule{16, 64, 4});
  const fmap::Map ref = ops::blur_reference(in, sigma, true);
  CHECK(max_abs_diff(dev, ref) < 1e-5);
  const double w0 = ops::gaussian_weights(sigma)[std::size_t(r)];
  const float tail = ops::gaussian_weights(sigma)[0];  // the smallest tap, g_r
  double worst_xyz = 0, worst_interior_w = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c)
        worst_xyz = std::max(worst_xyz, std::fabs(double(dev.get(x, y, c)) - n[c]));
      const bool interior = x >= r && y >= r && x < W - r && y < H - r;
      if (interior)
        worst_interior_w = std::max(worst_interior_w, std::fabs(dev.get(x, y, 3) - 1.0));
      else
        CHECK(dev.get(x, y, 3) < 1.0f - 0.5f * tail);  // some taps lie outside the map
    }
  CHECK(worst_xyz < 1e-6);  // even in the corners, where only a quarter of the kernel is on
  CHECK(worst_interior_w < 1e-6);
  // At a corner the kernel's share on the map is (sum_{k<=0} g_k)^2 = ((1 + g_0) / 2)^2.
  CHECK(dev.get(0, 0, 3) == doctest::Approx(std::pow((1.0 + w0) / 2.0, 2)).epsilon(1e-5));
  CHECK(dev.get(W - 1, H / 2, 3) == doctest::Approx((1.0 + w0) / 2.0).epsilon(1e-5));
}

TEST_CASE("the support mask keeps the background's normals out of the blur") {
  const int W = 48, H = 24;
  fmap::Map normals(W, H, 3), support(W, H, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool left = x < W / 2;
      normals.set(x, y, left ? 2 : 0, 1.0f);  // left (0, 0, 1), right (1, 0, 0): background
      support.set(x, y, 0, left ? 1.0f : 0.0f);
    }
  const auto prepared = ops::supported_normals(normals, &support);
  REQUIRE(prepared.bad_count == 0);
  const float sigma = 2.5f;
  const int r = ops::blur_radius(sigma);
  const double w0 = ops::gaussian_weights(sigma)[std::size_t(r)];
  const fmap::Map dev =
      ops::blur(runtime(), prepared.map, sigma, true, {}, ops::Schedule{16, 16, 4});
  CHECK(max_abs_diff(dev, ops::blur_reference(prepared.map, sigma, true)) < 1e-5);
  double worst = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W / 2 + r; ++x) {  // the surface and the background the kernel reaches
      worst = std::max(worst, std::fabs(double(dev.get(x, y, 0))));
      worst = std::max(worst, std::fabs(double(dev.get(x, y, 1))));
      worst = std::max(worst, std::fabs(dev.get(x, y, 2) - 1.0));
    }
  CHECK(worst < 1e-6);
  const int y = H / 2;  // vertically the whole kernel is on the map
  CHECK(dev.get(W / 2 - 1 - r, y, 3) == doctest::Approx(1.0).epsilon(1e-5));
  CHECK(dev.get(W / 2 - 1, y, 3) == doctest::Approx(0.5 + w0 / 2).epsilon(1e-5));
  CHECK(dev.get(W / 2, y, 3) == doctest::Approx(0.5 - w0 / 2).epsilon(1e-5));
  for (int x = W / 2 - r; x < W / 2 + r; ++x)
    CHECK(dev.get(x, y, 3) <= dev.get(x - 1, y, 3) + 1e-7f);
  CHECK(dev.get(W - 1, y, 3) == 0.0f);  // beyond the kernel's reach: no support at all
  // The same map blurred as an image (the paper's way) pulls the background in.
  fmap::Map as_image(W, H, 4);
  for (int yy = 0; yy < H; ++yy)
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c) as_image.set(x, yy, c, normals.get(x, yy, c));
      as_image.set(x, yy, 3, 1.0f);
    }
  CHECK(ops::blur(runtime(), as_image, sigma, true).get(W / 2 - 1, y, 0) > 0.3f);
}

TEST_CASE("tiled equals untiled on maps that are not multiples of the tile") {
  const int sizes[][2] = {{1, 1}, {17, 9}, {37, 53}, {100, 64}};
  unsigned seed = 10;
  for (const auto& s : sizes) {
    const fmap::Map in = random_supported(s[0], s[1], seed++);
    for (const float sigma : {1.0f, 4.0f}) {
      CAPTURE(s[0]);
      CAPTURE(s[1]);
      CAPTURE(sigma);
      const fmap::Map tiled = ops::blur(runtime(), in, sigma, true, {}, ops::Schedule{16, 64, 4});
      const fmap::Map whole = ops::blur(runtime(), in, sigma, true, {}, ops::Schedule{4096, 64, 4});
      CHECK(max_abs_diff(tiled, whole) <= 1e-6);
      CHECK(max_abs_diff(tiled, ops::blur_reference(in, sigma, true)) < 1e-5);
    }
  }
}

TEST_CASE("the schedule (work-group size, texels per item) does not change the blur") {
  const fmap::Map in = random_supported(53, 29, 20);
  const float sigma = 2.5f;
  const fmap::Map base = ops::blur(runtime(), in, sigma, true, {}, ops::Schedule{2048, 0, 1});
  CHECK(max_abs_diff(base, ops::blur_reference(in, sigma, true)) < 1e-5);
  for (const int wg : {0, 16, 64})
    for (const int tpi : {1, 4, 16}) {
      CAPTURE(wg);
      CAPTURE(tpi);
      CHECK(max_abs_diff(ops::blur(runtime(), in, sigma, true, {}, ops::Schedule{16, wg, tpi}),
                         base) <= 1e-6);
    }
}

TEST_CASE("half storage blurs within half rounding of float storage") {
  const fmap::Map in = random_supported(45, 38, 30, 1.0);
  const ops::Numerics half{fmap::Precision::f16, ops::BlurAlgorithm::direct};
  for (const float sigma : {1.0f, 4.0f}) {
    CAPTURE(sigma);
    const fmap::Map dev = ops::blur(runtime(), in, sigma, false, half, ops::Schedule{16, 64, 4});
    CHECK(dev.precision() == fmap::Precision::f16);
    const fmap::Map ref = ops::blur_reference(in, sigma, false);
    CHECK(max_abs_diff(dev.converted(fmap::Precision::f32), ref) < 2e-3);
    // Normalized: on full support, upper-hemisphere normals keep B.z (so |B.xyz|) away from 0.
    const fmap::Map devn = ops::blur(runtime(), in, sigma, true, half, ops::Schedule{16, 64, 4});
    CHECK(max_abs_diff(devn.converted(fmap::Precision::f32), ops::blur_reference(in, sigma, true)) <
          2e-3);
    // A half input with float storage is converted first, and blurs as the reference does.
    const fmap::Map in_half = in.converted(fmap::Precision::f16);
    CHECK(max_abs_diff(ops::blur(runtime(), in_half, sigma, false),
                       ops::blur_reference(in_half, sigma, false)) < 1e-5);
  }
}
