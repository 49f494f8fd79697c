#include <doctest/doctest.h>

#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/exr_row_reader.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {
map::Map ramp(int w, int h, int channels, float k) {
  map::Map m(w, h, channels);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, k * float(i % 977) - 3.0f);
  return m;
}
}  // namespace

TEST_CASE("ExrRowReader reads row ranges equal to the whole file's rows") {
  test::ScratchDir dir;
  const map::Map m = ramp(37, 90, 3, 0.25f);
  map::write_exr(dir.file("rows.exr"), m);
  map::ExrRowReader reader(dir.file("rows.exr"));
  CHECK(reader.width() == 37);
  CHECK(reader.height() == 90);
  CHECK(reader.channels() == 3);
  const map::Map band = reader.read_rows(20, 53);
  REQUIRE(band.height() == 33);
  for (int y = 0; y < 33; ++y)
    for (int x = 0; x < 37; ++x)
      for (int c = 0; c < 3; ++c) REQUIRE(band.get(x, y, c) == m.get(x, y + 20, c));
  CHECK_THROWS_AS(reader.read_rows(80, 91), InternalError);
  CHECK_THROWS_AS(map::ExrRowReader(dir.file("missing.exr")), InputError);
}

TEST_CASE("ExrRowReader's rows are 0-based within a data window that does not start at 0") {
  test::ScratchDir dir;
  const map::Map m = ramp(12, 30, 1, 1.0f);
  map::ExrWriteOptions o;
  o.has_windows = true;
  o.data_window = map::Box2i{-5, 40, 6, 69};  // 12 x 30
  o.display_window = map::Box2i{0, 0, 99, 99};
  map::write_exr(dir.file("window.exr"), m, o);
  map::ExrRowReader reader(dir.file("window.exr"));
  CHECK(reader.width() == 12);
  CHECK(reader.height() == 30);
  CHECK(reader.channels() == 1);
  const map::Map band = reader.read_rows(25, 30);  // the last five rows of the window
  REQUIRE(band.height() == 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 12; ++x) REQUIRE(band.get(x, y, 0) == m.get(x, y + 25, 0));
  CHECK_THROWS_AS(reader.read_rows(0, 31), InternalError);
}
