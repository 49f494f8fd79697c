#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "furrow/map/image_io.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/height_to_normals.hpp"
#include "furrow/ops/support.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

namespace {

const ops::Numerics kBox{map::Precision::f32, ops::BlurAlgorithm::box5};

map::Map random_supported(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  map::Map n(w, h, 3);
  for (std::size_t i = 0; i < n.value_count(); ++i) n.f32()[i] = g(rng) + (i % 3 == 2 ? 2.0f : 0);
  return ops::supported_normals(n).map;
}

using furrow::test::max_abs_diff;

// Degrees between the normalized xyz of two blurred maps, per texel with confidence >= 0.5.
std::vector<float> angles(const map::Map& a, const map::Map& b, float min_confidence) {
  std::vector<float> out;
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    if (a.get(4 * i + 3) < min_confidence) continue;
    // atan2(|a x b|, a . b): exact near zero angles and blind to the vectors' lengths, which
    // half storage rounds.
    double u[3], v[3];
    for (int c = 0; c < 3; ++c) {
      u[c] = a.get(4 * i + std::size_t(c));
      v[c] = b.get(4 * i + std::size_t(c));
    }
    const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
                 cz = u[0] * v[1] - u[1] * v[0];
    const double d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    out.push_back(float(std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), d) * 57.29577951308232));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("box5 radii approximate the Gaussian's variance") {
  for (float sigma : {2.0f, 5.0f, 16.0f, 64.0f}) {
    const auto r = ops::box_radii(sigma);
    double variance = 0;  // a box of width w has variance (w^2 - 1) / 12
    for (int ri : r) variance += ((2.0 * ri + 1) * (2.0 * ri + 1) - 1) / 12.0;
    CHECK(std::sqrt(variance) == doctest::Approx(sigma).epsilon(0.1));
  }
}

TEST_CASE("the box5 blur on the device matches its CPU reference") {
  for (float sigma : {3.0f, 8.0f}) {
    const map::Map in = random_supported(61, 47, 5);
    for (bool normalize : {false, true}) {
      const map::Map dev = ops::blur(test::cpu_runtime(), in, sigma, normalize, kBox);
      // The fixed-point sums are exact: the same bits before the normalization, which the
      // device computes its own way.
      CHECK(max_abs_diff(dev, ops::box_blur_reference(in, sigma, normalize)) <=
            (normalize ? 2e-7f : 0.0f));
    }
  }
}

TEST_CASE("box5 in tiles gives box5 untiled bit for bit") {
  const map::Map in = random_supported(83, 70, 6);
  ops::Schedule small, whole;
  small.tile_size = 16;
  whole.tile_size = 4096;
  const map::Map a = ops::blur(test::cpu_runtime(), in, 5.0f, true, kBox, small);
  const map::Map b = ops::blur(test::cpu_runtime(), in, 5.0f, true, kBox, whole);
  CHECK(max_abs_diff(a, b) == 0.0);
}

TEST_CASE("box5 keeps a constant surface constant") {
  map::Map n(40, 30, 3);
  for (std::size_t i = 0; i < n.texel_count(); ++i) {
    n.set(3 * i + 0, 0.6f);
    n.set(3 * i + 2, 0.8f);
  }
  const map::Map out =
      ops::blur(test::cpu_runtime(), ops::supported_normals(n).map, 6.0f, true, kBox);
  for (std::size_t i = 0; i < out.texel_count(); ++i) {
    REQUIRE(out.get(4 * i) == doctest::Approx(0.6f).epsilon(1e-5));
    REQUIRE(out.get(4 * i + 2) == doctest::Approx(0.8f).epsilon(1e-5));
  }
}

// The stated bound of box5 against the direct convolution (README, "Numerics and schedule"),
// on real skin: a 512 x 512 crop of the Lee Perry-Smith 4K displacement, as normals.
TEST_CASE("box5 stays within its stated bound of the direct blur on real skin") {
  const auto path =
      test::shared_data_or_skip("leeperrysmith/Infinite-Level_02_Disp_NoSmoothUV-4096.jpg");
  if (path.empty()) return;
  const map::Map disp = map::read_image(path.string());
  map::Map crop(512, 512, 1);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) crop.set(x, y, 0, disp.get(1700 + x, 1100 + y, 0));
  const map::Map in = ops::supported_normals(ops::height_to_normals(crop, 8.0f)).map;
  for (float sigma : {8.0f, 16.0f, 32.0f}) {
    const map::Map direct = ops::blur(test::cpu_runtime(), in, sigma, true);
    for (auto storage : {map::Precision::f32, map::Precision::f16}) {
      const map::Map box = ops::blur(test::cpu_runtime(), in, sigma, true,
                                     ops::Numerics{storage, ops::BlurAlgorithm::box5});
      for (float c : {0.5f, 0.999f}) {
        const auto a = angles(direct, box.converted(map::Precision::f32), c);
        const float p999 = a[std::size_t(0.999 * double(a.size()))];
        MESSAGE("sigma " << sigma << ", " << std::string(map::to_string(storage))
                         << ", confidence >= " << c << ": box vs direct, 99.9th percentile " << p999
                         << " degrees, max " << a.back());
        // Stated bounds: 0.05 degrees where the whole kernel is on the surface, 0.35 near the
        // chart's border (confidence 0.5 to 1), where a box and a Gaussian cut off differently.
        CHECK(p999 < (c > 0.9f ? 0.05f : 0.35f));
      }
    }
  }
}

TEST_CASE("the box5 blur in half storage stays close to its float reference") {
  const map::Map in = random_supported(64, 64, 9);
  for (float sigma : {4.0f, 8.0f, 16.0f}) {
    const map::Map dev = ops::blur(test::cpu_runtime(), in, sigma, false,
                                   ops::Numerics{map::Precision::f16, ops::BlurAlgorithm::box5});
    MESSAGE("sigma " << sigma << ": max difference "
                     << max_abs_diff(dev.converted(map::Precision::f32),
                                     ops::box_blur_reference(in, sigma, false)));
    CHECK(max_abs_diff(dev.converted(map::Precision::f32),
                       ops::box_blur_reference(in, sigma, false)) < 4e-3f);
  }
}
