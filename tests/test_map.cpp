#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/map.hpp"

using furrow::map::float_to_half;
using furrow::map::floats_to_halves;
using furrow::map::half_to_float;
using furrow::map::halves_to_floats;
using furrow::map::Map;
using furrow::map::Precision;

TEST_CASE("a new map is zero-filled with the asked size, channels and precision") {
  const Map m(17, 9, 3, Precision::f16);
  CHECK(m.width() == 17);
  CHECK(m.height() == 9);
  CHECK(m.channels() == 3);
  CHECK(m.precision() == Precision::f16);
  CHECK_FALSE(m.empty());
  CHECK(m.texel_count() == 17u * 9u);
  CHECK(m.value_count() == 17u * 9u * 3u);
  CHECK(m.byte_size() == 17u * 9u * 3u * 2u);
  for (std::size_t i = 0; i < m.value_count(); ++i) REQUIRE(m.get(i) == 0.0f);
  CHECK_FALSE(m.has_mask());
  CHECK(Map().empty());
}

TEST_CASE("a map refuses non-positive sizes and channel counts outside 1 to 4") {
  CHECK_THROWS_AS(Map(0, 4, 1), furrow::InputError);
  CHECK_THROWS_AS(Map(4, -1, 1), furrow::InputError);
  CHECK_THROWS_AS(Map(4, 4, 0), furrow::InputError);
  CHECK_THROWS_AS(Map(4, 4, 5), furrow::InputError);
  try {
    Map(4, 4, 7);
    FAIL("expected InputError");
  } catch (const furrow::InputError& e) {
    CHECK(std::string(e.what()).find("7") != std::string::npos);
    CHECK(std::string(e.what()).find("map::Map") != std::string::npos);
  }
}

TEST_CASE("texel (x, y) channel c lives at index (y * width + x) * channels + c") {
  Map m(5, 3, 4);
  m.set(3, 2, 1, 42.0f);
  CHECK(m.f32()[(2 * 5 + 3) * 4 + 1] == 42.0f);
  CHECK(m.get(3, 2, 1) == 42.0f);
  m.set(std::size_t(7), -1.5f);
  CHECK(m.get(1, 0, 3) == -1.5f);
}

TEST_CASE("float_to_half gives the IEEE binary16 bit patterns") {
  CHECK(float_to_half(0.0f) == 0x0000);
  CHECK(float_to_half(-0.0f) == 0x8000);
  CHECK(float_to_half(1.0f) == 0x3c00);
  CHECK(float_to_half(0.5f) == 0x3800);
  CHECK(float_to_half(-2.0f) == 0xc000);
  CHECK(float_to_half(65504.0f) == 0x7bff);
  CHECK(float_to_half(std::ldexp(1.0f, -24)) == 0x0001);  // smallest subnormal
  CHECK(float_to_half(std::ldexp(1.0f, -14)) == 0x0400);  // smallest normal
  CHECK(float_to_half(std::numeric_limits<float>::infinity()) == 0x7c00);
  CHECK(float_to_half(-std::numeric_limits<float>::infinity()) == 0xfc00);
  const std::uint16_t nan = float_to_half(std::numeric_limits<float>::quiet_NaN());
  CHECK((nan & 0x7c00) == 0x7c00);
  CHECK((nan & 0x03ff) != 0);
}

TEST_CASE("float_to_half rounds to nearest, ties to even") {
  const float ulp1 = std::ldexp(1.0f, -10);                      // half's spacing just above 1
  CHECK(float_to_half(1.0f + 0.5f * ulp1) == 0x3c00);            // tie: down to the even 1.0
  CHECK(float_to_half(1.0f + 1.5f * ulp1) == 0x3c02);            // tie: up to the even mantissa
  CHECK(float_to_half(1.0f + 0.51f * ulp1) == 0x3c01);           // above the tie: up
  CHECK(float_to_half(1.0f + 0.49f * ulp1) == 0x3c00);           // below the tie: down
  CHECK(float_to_half(std::ldexp(1.0f, -25)) == 0x0000);         // subnormal tie to even 0
  CHECK(float_to_half(3.0f * std::ldexp(1.0f, -25)) == 0x0002);  // subnormal tie to even 2
  CHECK(float_to_half(65519.0f) == 0x7bff);                      // below the tie to infinity
  CHECK(float_to_half(65520.0f) == 0x7c00);                      // tie: rounds to infinity
}

TEST_CASE("half_to_float inverts float_to_half for every half bit pattern but NaN") {
  for (unsigned bits = 0; bits < 0x10000u; ++bits) {
    const float f = half_to_float(std::uint16_t(bits));
    const bool is_nan = (bits & 0x7c00u) == 0x7c00u && (bits & 0x03ffu) != 0;
    if (is_nan) {
      REQUIRE(std::isnan(f));
    } else {
      REQUIRE(float_to_half(f) == bits);
    }
  }
}

TEST_CASE("half maps store binary16 bit patterns and round on set") {
  Map m(2, 2, 1, Precision::f16);
  m.set(1, 1, 0, 1.0f);
  CHECK(m.f16()[3] == 0x3c00);
  m.set(0, 0, 0, 0.1f);
  CHECK(m.f16()[0] == float_to_half(0.1f));
  CHECK(m.get(0, 0, 0) == half_to_float(float_to_half(0.1f)));
  CHECK(m.get(0, 0, 0) != 0.1f);
}

TEST_CASE("converted() narrows to half with rounding and widens back exactly, keeping the mask") {
  Map m(3, 2, 2);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, 0.1f * float(i) - 0.25f);
  m.mask()[4] = 0;
  const Map h = m.converted(Precision::f16);
  REQUIRE(h.precision() == Precision::f16);
  CHECK(h.width() == 3);
  CHECK(h.channels() == 2);
  for (std::size_t i = 0; i < m.value_count(); ++i) {
    REQUIRE(h.f16()[i] == float_to_half(m.get(i)));
  }
  CHECK_FALSE(h.valid(1, 1));
  CHECK(h.valid(0, 1));
  const Map back = h.converted(Precision::f32);
  for (std::size_t i = 0; i < m.value_count(); ++i) REQUIRE(back.get(i) == h.get(i));
  CHECK_FALSE(back.valid(1, 1));
  const Map same = m.converted(Precision::f32);
  CHECK(std::memcmp(same.data(), m.data(), m.byte_size()) == 0);
}

TEST_CASE("the typed accessors throw InternalError on the wrong precision") {
  Map f(2, 2, 1, Precision::f32);
  Map h(2, 2, 1, Precision::f16);
  CHECK_THROWS_AS(f.f16(), furrow::InternalError);
  CHECK_THROWS_AS(h.f32(), furrow::InternalError);
  const Map& cf = f;
  CHECK_THROWS_AS(cf.f16(), furrow::InternalError);
  CHECK_NOTHROW(f.f32());
  CHECK_NOTHROW(h.f16());
}

TEST_CASE("the mask is created all valid on first use and valid() reads it") {
  Map m(4, 3, 1);
  CHECK(m.valid(2, 2));
  auto& mask = m.mask();
  CHECK(m.has_mask());
  REQUIRE(mask.size() == 12u);
  for (auto v : mask) CHECK(v == 1);
  mask[2 * 4 + 1] = 0;
  CHECK_FALSE(m.valid(1, 2));
  CHECK(m.valid(2, 1));
}

TEST_CASE("precision names parse and print - a bad name gives UsageError naming it") {
  using furrow::map::parse_precision;
  CHECK(parse_precision("float") == Precision::f32);
  CHECK(parse_precision("f32") == Precision::f32);
  CHECK(parse_precision("half") == Precision::f16);
  CHECK(parse_precision("f16") == Precision::f16);
  CHECK(std::string(furrow::map::to_string(Precision::f32)) == "float");
  CHECK(std::string(furrow::map::to_string(Precision::f16)) == "half");
  CHECK(furrow::map::bytes_per_channel(Precision::f32) == 4u);
  CHECK(furrow::map::bytes_per_channel(Precision::f16) == 2u);
  try {
    parse_precision("double");
    FAIL("expected UsageError");
  } catch (const furrow::UsageError& e) {
    CHECK(std::string(e.what()).find(
              "precision \"double\": expected one of float, half, f32, f16") != std::string::npos);
    CHECK(e.code() == furrow::ExitCode::usage);
  }
}

TEST_CASE("the bulk conversions give float_to_half's and half_to_float's bits") {
  // Every half, and around every half the floats where rounding turns: the midpoints to its
  // neighbours (ties to even) and one float either side; NaNs, infinities, signed zeros,
  // subnormals of both; odd lengths for the vector paths' tails. (Checked once over all 2^32
  // floats: the same bits.)
  std::vector<float> f;
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    const float v = half_to_float(std::uint16_t(h));
    const float next = half_to_float(std::uint16_t(h + 1));
    f.push_back(v);
    if (std::isfinite(v) && std::isfinite(next) && (h & 0x7fff) != 0x7bff && h != 0x7fff) {
      const float mid = 0.5f * (v + next);
      f.insert(f.end(), {mid, std::nextafter(mid, v), std::nextafter(mid, next)});
    }
  }
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t b = bits(rng);
    float v;
    std::memcpy(&v, &b, 4);
    f.push_back(v);
  }
  f.insert(f.end(),
           {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
            std::numeric_limits<float>::quiet_NaN(), 1e-45f, -1e-40f, 65520.0f, 1e9f});
  for (const std::size_t n : {f.size(), f.size() - 3, std::size_t(7), std::size_t(0)}) {
    std::vector<std::uint16_t> h(n + 1, 0xabcd);
    floats_to_halves(f.data(), n, h.data());
    for (std::size_t i = 0; i < n; ++i) REQUIRE(h[i] == float_to_half(f[i]));
    CHECK(h[n] == 0xabcd);  // nothing written past n
  }
  std::vector<std::uint16_t> every(0x10000 + 5);
  for (std::size_t i = 0; i < every.size(); ++i) every[i] = std::uint16_t(i);
  std::vector<float> back(every.size());
  halves_to_floats(every.data(), every.size(), back.data());
  for (std::size_t i = 0; i < every.size(); ++i) {
    const float expected = half_to_float(every[i]);
    REQUIRE(std::memcmp(&back[i], &expected, 4) == 0);  // NaN payloads too
  }
}
