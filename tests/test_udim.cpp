#include <doctest/doctest.h>

#include "furrow/error.hpp"
#include "furrow/mesh/udim.hpp"

using namespace furrow;

TEST_CASE("UDIM tiles: a UV's tile, a tile's corner, a mesh's tiles by its triangles") {
  CHECK(mesh::udim_tile({0.5, 0.5}) == 1001);
  CHECK(mesh::udim_tile({1.0, 0.0}) == 1002);  // a tile's left and lower edges are its own
  CHECK(mesh::udim_tile({9.9, 0.2}) == 1010);
  CHECK(mesh::udim_tile({12.0, 0.2}) == 1010);  // ten to a row: the column is kept to 0..9
  CHECK(mesh::udim_tile({0.3, 1.5}) == 1011);
  CHECK(mesh::udim_tile({-0.5, -2.0}) == 1001);  // left of and below the first tile: its
  CHECK(mesh::udim_origin(1001) == mesh::Vec2{0, 0});
  CHECK(mesh::udim_origin(1002) == mesh::Vec2{1, 0});
  CHECK(mesh::udim_origin(1010) == mesh::Vec2{9, 0});
  CHECK(mesh::udim_origin(1023) == mesh::Vec2{2, 2});
  for (int tile : {1001, 1002, 1010, 1011, 1099, 1999}) {
    CAPTURE(tile);
    CHECK(mesh::is_udim_tile(tile));
    const mesh::Vec2 o = mesh::udim_origin(tile);
    CHECK(mesh::udim_tile({o[0] + 0.5, o[1] + 0.5}) == tile);
  }
  CHECK_FALSE(mesh::is_udim_tile(1000));
  CHECK_FALSE(mesh::is_udim_tile(2001));

  // Two triangles in 1001, one in 1003, and one whose corners straddle 1001 and 1002: it goes
  // by its centroid.
  mesh::Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 1, 2}, {0, 1, 2}, {0, 1, 2}};
  m.uvs = {{0.1, 0.1}, {0.9, 0.1}, {0.1, 0.9}, {2.1, 0.1}, {2.9, 0.1},
           {2.1, 0.9}, {0.8, 0.1}, {1.9, 0.1}, {1.9, 0.9}};
  m.triangle_uvs = {{0, 1, 2}, {0, 2, 1}, {3, 4, 5}, {6, 7, 8}};
  CHECK(mesh::triangle_udim_tiles(m) == std::vector<int>{1001, 1001, 1003, 1002});
  CHECK(mesh::udim_tiles(m) == std::vector<int>{1001, 1002, 1003});
  CHECK(mesh::udim_span(mesh::udim_tiles(m)) == "1001 to 1003");
  CHECK(mesh::udim_span({1001}) == "1001");
  mesh::Mesh no_uvs = m;
  no_uvs.uvs.clear();
  no_uvs.triangle_uvs.clear();
  CHECK(mesh::triangle_udim_tiles(no_uvs).empty());
  CHECK(mesh::udim_tiles(no_uvs) == std::vector<int>{1001});
}

TEST_CASE("UDIM tile lists: all, or tile numbers, anything else is refused naming it") {
  CHECK(mesh::parse_udim_tiles("all").empty());
  CHECK(mesh::parse_udim_tiles("1001") == std::vector<int>{1001});
  CHECK(mesh::parse_udim_tiles("1004,1001,1004") == std::vector<int>{1001, 1004});
  for (const char* bad : {"", "1000", "2001", "1001,", ",1001", "1001;1002", "x", "01001", "-1001",
                          "1001 ", "99999999999"})
    CHECK_THROWS_WITH_AS(mesh::parse_udim_tiles(bad),
                         doctest::Contains("expected all or tile numbers"), InputError);
}
