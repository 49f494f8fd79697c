#include <doctest/doctest.h>

#include <random>

#include "furrow/graph/executor.hpp"
#include "furrow/map/sparse_map.hpp"
#include "furrow/ops/tile_chain.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

// 70 x 45 (default), 3 channels: noise in a disc, zero elsewhere (tiles of 16: edge tiles of 6
// and 13).
map::Map disc(map::Precision p, int width = 70, int height = 45) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  map::Map m(width, height, 3);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if ((x - 30) * (x - 30) + (y - 20) * (y - 20) < 15 * 15)
        for (int c = 0; c < 3; ++c) m.set(x, y, c, g(rng));
  return p == map::Precision::f16 ? m.converted(p) : m;
}

bool any_nonzero(const map::Map& m, map::Rect r) {
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x)
      for (int c = 0; c < m.channels(); ++c)
        if (m.get(x, y, c) != 0.0f) return true;
  return false;
}

}  // namespace

TEST_CASE("a map held by tiles keeps the tiles asked for and reads back whole") {
  for (auto p : {map::Precision::f32, map::Precision::f16}) {
    const map::Map m = disc(p);
    const map::SparseMap s(m, 16, any_nonzero);
    CHECK(s.tiles_x() == 5);
    CHECK(s.tiles_y() == 3);
    CHECK(s.tiles() == 15);
    CHECK(s.tiles_kept() > 0);
    CHECK(s.tiles_kept() < s.tiles());
    CHECK(s.index(4, 0) == -1);  // the top right corner: outside the disc
    CHECK(s.index(1, 1) >= 0);
    CHECK(s.first_kept(0) == 0);
    CHECK(s.first_kept(3) == int(s.tiles_kept()));
    CHECK(s.compact().width() == 16 * 16);
    CHECK(s.compact().height() == int(s.tiles_kept()));
    CHECK(s.byte_size() < m.byte_size());
    const map::Map back = s.dense();
    CHECK(back.precision() == p);
    CHECK(test::max_abs_diff(back, m) == 0.0);
    // Nothing kept: no stored tiles, zeros back; everything kept: the map itself.
    const map::SparseMap none(m, 16, [](const map::Map&, map::Rect) { return false; });
    CHECK(none.tiles_kept() == 0);
    CHECK(none.compact().empty());
    CHECK(test::max_abs_diff(none.dense(), map::Map(70, 45, 3, p)) == 0.0);
    const map::SparseMap all(m, 64, [](const map::Map&, map::Rect) { return true; });
    CHECK(all.tiles_kept() == 2);
    CHECK(test::max_abs_diff(all.dense(), m) == 0.0);
  }
}

TEST_CASE("rows of a map held by tiles upload as the dense map's rows, in either precision") {
  graph::Executor ex({&test::cpu_runtime()});
  for (auto held : {map::Precision::f16, map::Precision::f32})
    for (auto storage : {map::Precision::f32, map::Precision::f16}) {
      CAPTURE(int(held));
      CAPTURE(int(storage));
      ops::Numerics nu;
      nu.storage = storage;
      // 70 wide: a texel at a time; 96: runs of 16 (kernel expand_tiles16).
      for (const int width : {70, 96}) {
        CAPTURE(width);
        const map::Map m = disc(held, width);
        const map::SparseMap s(m, 16, any_nonzero);
        const map::Map want = m.converted(storage);
        // Rows across tile rows, inside one, at the bottom edge, and rows with no stored tile.
        for (const map::Rect r : {map::Rect{0, 5, width, 30}, map::Rect{0, 17, width, 9},
                                  map::Rect{0, 40, width, 5}, map::Rect{0, 0, width, 45}}) {
          CAPTURE(r.y);
          graph::TaskGraph gr;
          ops::TileChain chain(ex, gr, "sparse", nu);
          const auto t = chain.upload_sparse(s, r, 3);
          map::Map out(r.width, r.height, 3, storage);
          chain.download(t, out, {0, 0, r.width, r.height});
          ex.run(gr).wait();
          bool same = true;
          for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x)
              for (int c = 0; c < 3; ++c)
                same = same && out.get(x, y, c) == want.get(r.x + x, r.y + y, c);
          CHECK(same);
        }
      }
      // A band with no stored tile at all: zeros.
      const map::Map m = disc(held);
      const map::SparseMap none(m, 16, [](const map::Map&, map::Rect) { return false; });
      graph::TaskGraph gr;
      ops::TileChain chain(ex, gr, "none", nu);
      const auto t = chain.upload_sparse(none, {0, 3, 70, 20}, 3);
      map::Map out(70, 20, 3, storage);
      for (std::size_t i = 0; i < out.value_count(); ++i) out.set(i, 5.0f);
      chain.download(t, out, {0, 0, 70, 20});
      ex.run(gr).wait();
      CHECK(test::max_abs_diff(out, map::Map(70, 20, 3, storage)) == 0.0);
    }
}
