#include <doctest/doctest.h>

#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/exr_tile_writer.hpp"
#include "furrow/map/tile_grid.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {
map::Map ramp(int w, int h, int channels, float k) {
  map::Map m(w, h, channels);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, k * float(i % 977) - 3.0f);
  return m;
}
}  // namespace

TEST_CASE("ExrTileWriter assembles a file from bands and rectangles in any order") {
  test::ScratchDir dir;
  const int w = 100, h = 150;  // file tiles of 32: partial tiles on both edges
  const map::Map a = ramp(w, h, 4, 0.5f), b = ramp(w, h, 1, -0.125f);
  map::ExrWriteOptions o;
  o.tile_width = o.tile_height = 32;
  o.attributes["furrow.test"] = "bands";
  {
    map::ExrTileWriter writer(dir.file("bands.exr"), w, h, {{"s1", 4}, {"m", 1}}, o);
    // Rows 64..149 from full maps in two rectangles, then rows 0..63 as a local band.
    writer.write(map::Rect{0, 96, w, 54}, {&a, &b});
    writer.write(map::Rect{0, 64, w, 32}, {&a, &b});
    map::Map la(w, 64, 4), lb(w, 64, 1);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < w; ++x) {
        for (int c = 0; c < 4; ++c) la.set(x, y, c, a.get(x, y, c));
        lb.set(x, y, 0, b.get(x, y, 0));
      }
    CHECK(!std::filesystem::exists(dir.file("bands.exr")));  // nothing under the name yet
    writer.write_local(map::Rect{0, 0, w, 64}, {&la, &lb});
    writer.commit();
  }
  map::ExrLayout layout;
  const auto layers =
      map::read_exr_layers(dir.file("bands.exr"), {"s1", "m"}, map::Precision::f32, &layout);
  CHECK(layout.attributes.at("furrow.test") == "bands");
  for (std::size_t i = 0; i < a.value_count(); ++i) REQUIRE(layers[0].map.get(i) == a.get(i));
  for (std::size_t i = 0; i < b.value_count(); ++i) REQUIRE(layers[1].map.get(i) == b.get(i));
}

TEST_CASE("an ExrTileWriter missing tiles leaves no file") {
  test::ScratchDir dir;
  const map::Map a = ramp(64, 64, 4, 1.0f);
  map::ExrWriteOptions o;
  o.tile_width = o.tile_height = 32;
  {
    map::ExrTileWriter writer(dir.file("partial.exr"), 64, 64, {{"s1", 4}}, o);
    writer.write(map::Rect{0, 0, 64, 32}, {&a});
    CHECK_THROWS_AS(writer.commit(), InternalError);
  }
  CHECK(std::filesystem::is_empty(dir.path()));
}
