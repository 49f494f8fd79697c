#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "furrow/error.hpp"
#include "furrow/map/content_check.hpp"

using namespace furrow;

namespace {

// Unit normals tilted over the map, zero (no surface) in a border of `border` texels.
map::Map tilted(int size, int border) {
  map::Map m(size, size, 4);
  for (int y = border; y < size - border; ++y)
    for (int x = border; x < size - border; ++x) {
      const double a = 0.05 * x, b = 0.03 * y;
      const double n[3] = {std::sin(a), std::sin(b) * std::cos(a), std::cos(a) * std::cos(b)};
      for (int c = 0; c < 3; ++c) m.set(x, y, c, float(n[c]));
      m.set(x, y, 3, 1.0f);
    }
  return m;
}

}  // namespace

TEST_CASE("unit normals pass the check, zero texels (no surface) left out") {
  const map::Map m = tilted(40, 6);
  map::NormalCheck check;
  check.add(m, 0);
  CHECK(check.nonzero == 28u * 28u);
  CHECK(check.off_unit == 0);
  CHECK(check.passes());
  CHECK_NOTHROW(map::require_unit_normals(m, "fine.exr"));
  // Rows added band by band count as the whole map.
  map::NormalCheck banded;
  for (int y0 = 0; y0 < 40; y0 += 16) {
    const int y1 = std::min(40, y0 + 16);
    map::Map rows(40, y1 - y0, 4);
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < 40; ++x)
        for (int c = 0; c < 4; ++c) rows.set(x, y - y0, c, m.get(x, y, c));
    banded.add(rows, y0);
  }
  CHECK(banded.nonzero == check.nonzero);
}

TEST_CASE("a few texels off unit pass, a colour-encoded map, a picture or nothing do not") {
  map::Map some = tilted(40, 0);
  some.set(3, 5, 0, NAN);   // counted off unit
  some.set(7, 9, 2, 3.0f);  // far off
  CHECK_NOTHROW(map::require_unit_normals(some, "some.exr"));
  map::NormalCheck c;
  c.add(some, 0);
  CHECK(c.off_unit == 2);
  CHECK(c.x == 3);
  CHECK(c.y == 5);

  // The same normals stored as colour, 0.5 + 0.5 n: refused, naming the file and the first texel.
  map::Map colour = tilted(40, 0);
  for (std::size_t i = 0; i < colour.texel_count(); ++i)
    for (std::size_t k = 0; k < 3; ++k) colour.set(4 * i + k, 0.5f + 0.5f * colour.get(4 * i + k));
  CHECK_THROWS_WITH_AS(map::require_unit_normals(colour, "colour.exr"),
                       doctest::Contains("'colour.exr': texel (0, 0) is (0.5, 0.5, 1)"),
                       InputError);
  CHECK_THROWS_WITH_AS(map::require_unit_normals(colour, "colour.exr"),
                       doctest::Contains("expected unit normals"), InputError);
  // A grey picture.
  map::Map grey(16, 16, 3);
  for (std::size_t i = 0; i < grey.value_count(); ++i) grey.set(i, 0.18f);
  CHECK_THROWS_AS(map::require_unit_normals(grey, "grey.exr"), InputError);
  // Nothing at all.
  CHECK_THROWS_WITH_AS(map::require_unit_normals(map::Map(16, 16, 3), "black.exr"),
                       doctest::Contains("every texel is zero"), InputError);
}

TEST_CASE("a height map is one channel or grey, a normal map given as heights is refused") {
  map::Map one(16, 16, 1);
  for (std::size_t i = 0; i < one.value_count(); ++i) one.set(i, float(i % 7) / 7.0f);
  CHECK_NOTHROW(map::require_height_map(one, "height.exr"));
  // Grey in three channels, as an 8-bit PNG of a displacement stores it.
  map::Map grey(16, 16, 3);
  for (std::size_t i = 0; i < grey.texel_count(); ++i)
    for (std::size_t k = 0; k < 3; ++k) grey.set(3 * i + k, float(i % 11) / 11.0f);
  CHECK_NOTHROW(map::require_height_map(grey, "grey.png"));
  CHECK_THROWS_WITH_AS(map::require_height_map(tilted(40, 0), "normal.exr"),
                       doctest::Contains("'normal.exr': texel ("), InputError);
  CHECK_THROWS_WITH_AS(map::require_height_map(tilted(40, 0), "normal.exr"),
                       doctest::Contains("expected a displacement map"), InputError);
  // A NaN or infinite height gave NaN normals around it, with exit 0.
  map::Map holes = one;
  holes.set(3 * 16 + 5, std::numeric_limits<float>::quiet_NaN());
  holes.set(200, std::numeric_limits<float>::infinity());
  CHECK_THROWS_WITH_AS(map::require_height_map(holes, "height.exr"),
                       doctest::Contains("'height.exr': the height at texel (5, 3) is nan, and 2 "
                                         "texel(s) in all are not finite"),
                       InputError);
}
