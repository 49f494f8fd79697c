#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/tile_grid.hpp"

using namespace furrow;
using map::Rect;
using map::TileGrid;

namespace {

bool inside(const Rect& inner, const Rect& outer) {
  return inner.x >= outer.x && inner.y >= outer.y &&
         inner.x + inner.width <= outer.x + outer.width &&
         inner.y + inner.height <= outer.y + outer.height;
}

// How many tile cores cover each texel of the grid's map.
std::vector<int> core_coverage(const TileGrid& g) {
  std::vector<int> n(std::size_t(g.width()) * std::size_t(g.height()), 0);
  for (const auto& t : g.tiles())
    for (int y = t.core.y; y < t.core.y + t.core.height; ++y)
      for (int x = t.core.x; x < t.core.x + t.core.width; ++x)
        if (x >= 0 && y >= 0 && x < g.width() && y < g.height())
          ++n[std::size_t(y) * std::size_t(g.width()) + std::size_t(x)];
  return n;
}

struct Case {
  int width, height, tile_width, tile_height, halo;
};

// Sizes that divide evenly and that leave partial tiles on the right and bottom, tiles larger
// than the map, one-texel maps and tiles, and halos wider than a tile.
const Case k_cases[] = {{64, 64, 16, 16, 0},  {100, 37, 16, 16, 3}, {17, 250, 32, 8, 5},
                        {5, 5, 64, 64, 2},    {1, 1, 1, 1, 0},      {33, 20, 1, 7, 1},
                        {48, 40, 16, 16, 40}, {256, 3, 256, 1, 2}};

}  // namespace

TEST_CASE("tile cores cover every texel of the map exactly once and stay inside it") {
  for (const Case& c : k_cases) {
    CAPTURE(c.width);
    CAPTURE(c.height);
    CAPTURE(c.tile_width);
    CAPTURE(c.tile_height);
    const TileGrid g(c.width, c.height, c.tile_width, c.tile_height, c.halo);
    const Rect whole{0, 0, c.width, c.height};
    std::size_t area = 0;
    for (const auto& t : g.tiles()) {
      CHECK(inside(t.core, whole));
      CHECK(t.core.width >= 1);
      CHECK(t.core.height >= 1);
      CHECK(t.core.width <= c.tile_width);
      CHECK(t.core.height <= c.tile_height);
      area += t.core.area();
    }
    CHECK(area == whole.area());
    const auto n = core_coverage(g);
    CHECK(std::all_of(n.begin(), n.end(), [](int k) { return k == 1; }));
  }
}

TEST_CASE("tile counts are the ceilings of map size over tile size, listed row by row") {
  for (const Case& c : k_cases) {
    CAPTURE(c.width);
    CAPTURE(c.height);
    const TileGrid g(c.width, c.height, c.tile_width, c.tile_height, c.halo);
    CHECK(g.columns() == (c.width + c.tile_width - 1) / c.tile_width);
    CHECK(g.rows() == (c.height + c.tile_height - 1) / c.tile_height);
    CHECK(g.size() == std::size_t(g.columns()) * std::size_t(g.rows()));
    const auto tiles = g.tiles();
    REQUIRE(tiles.size() == g.size());
    for (int j = 0; j < g.rows(); ++j)
      for (int i = 0; i < g.columns(); ++i) {
        const auto& t = tiles[std::size_t(j * g.columns() + i)];
        CHECK(t.index == j * g.columns() + i);
        CHECK(t.core.x == i * c.tile_width);
        CHECK(t.core.y == j * c.tile_height);
        CHECK(g.tile(t.index).core == t.core);
        CHECK(g.tile(t.index).halo == t.halo);
      }
  }
  // The square constructor is the rectangular one with equal sides.
  const TileGrid square(100, 37, 16, 3);
  CHECK(square.tile_width() == 16);
  CHECK(square.tile_height() == 16);
  CHECK(square.columns() == 7);
  CHECK(square.rows() == 3);
  CHECK(square.halo() == 3);
}

TEST_CASE("halos grow the core by the halo on every side and are clamped at the map's edges") {
  for (const Case& c : k_cases) {
    CAPTURE(c.width);
    CAPTURE(c.height);
    CAPTURE(c.halo);
    const TileGrid g(c.width, c.height, c.tile_width, c.tile_height, c.halo);
    const Rect whole{0, 0, c.width, c.height};
    std::size_t largest = 0;
    for (const auto& t : g.tiles()) {
      CHECK(inside(t.core, t.halo));
      CHECK(inside(t.halo, whole));
      CHECK(t.halo.x == std::max(0, t.core.x - c.halo));
      CHECK(t.halo.y == std::max(0, t.core.y - c.halo));
      CHECK(t.halo.x + t.halo.width == std::min(c.width, t.core.x + t.core.width + c.halo));
      CHECK(t.halo.y + t.halo.height == std::min(c.height, t.core.y + t.core.height + c.halo));
      largest = std::max(largest, t.halo.area());
    }
    CHECK(g.max_halo_area() == largest);
  }
  // An interior tile keeps its whole halo; a corner tile loses it on the two outer sides.
  const TileGrid g(64, 64, 16, 16, 4);
  const auto interior = g.tile(1 * 4 + 1);
  CHECK(interior.halo == Rect{12, 12, 24, 24});
  const auto corner = g.tile(0);
  CHECK(corner.halo == Rect{0, 0, 20, 20});
  const auto last = g.tile(int(g.size()) - 1);
  CHECK(last.halo == Rect{44, 44, 20, 20});
  // Halo 0: the halo is the core.
  for (const auto& t : TileGrid(50, 30, 16, 0).tiles()) CHECK(t.halo == t.core);
}

TEST_CASE("bands are full-width tiles of about tile_size^2 texels whose halos are whole rows") {
  const TileGrid b = TileGrid::bands(1000, 700, 64, 6);  // 4096 texels: 4 rows a band
  CHECK(b.tile_width() == 1000);
  CHECK(b.tile_height() == 4);
  CHECK(b.columns() == 1);
  CHECK(b.rows() == 175);
  for (const auto& t : b.tiles()) {
    CHECK(t.core.x == 0);
    CHECK(t.core.width == 1000);
    CHECK(t.halo.x == 0);
    CHECK(t.halo.width == 1000);  // a band's halo is contiguous rows of the map
  }
  // A map wider than tile_size^2 still gets bands of one row; a short map one band.
  CHECK(TileGrid::bands(10000, 50, 16, 0).tile_height() == 1);
  const TileGrid one = TileGrid::bands(64, 10, 256, 2);
  CHECK(one.size() == 1);
  CHECK(one.tile(0).core == Rect{0, 0, 64, 10});
  CHECK(one.tile(0).halo == Rect{0, 0, 64, 10});
}

TEST_CASE("a grid refuses non-positive sizes and negative halos, tile() refuses bad indices") {
  CHECK_THROWS_AS(TileGrid(0, 10, 16), InputError);
  CHECK_THROWS_AS(TileGrid(10, -1, 16), InputError);
  CHECK_THROWS_AS(TileGrid(10, 10, 0), InputError);
  CHECK_THROWS_AS(TileGrid(10, 10, 16, 0, 0), InputError);
  CHECK_THROWS_AS(TileGrid(10, 10, 16, -1), InputError);
  const TileGrid g(40, 40, 16);
  CHECK_THROWS_AS(g.tile(-1), InternalError);
  CHECK_THROWS_AS(g.tile(int(g.size())), InternalError);
  CHECK_NOTHROW(g.tile(int(g.size()) - 1));
}
