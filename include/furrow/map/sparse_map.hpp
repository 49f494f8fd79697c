// A map held by square tiles, only the tiles that carry something stored: the setup's details,
// whose detail vanishes off the support and over smooth skin (issue "Frames at the cost of their
// work", item 4), held in a fraction of a dense map's bytes. A tile left out reads as zero.
//
// The stored tiles lie in compact(), tile k as its row k (tile_size^2 texels, row-major within
// the tile, zero past the map's edge), in the map's tile order (row-major). So the stored tiles
// of a band of rows are consecutive rows of compact(), which ops::TileChain::upload_sparse
// uploads as one rect and expands on the device.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/map/tile_grid.hpp"

namespace furrow::map {

class SparseMap {
 public:
  using Keep = std::function<bool(const Map& m, Rect tile)>;
  SparseMap() = default;
  // `m` by tiles of `tile_size` texels square (1 or more); tile r is stored where keep(m, r).
  SparseMap(const Map& m, int tile_size, const Keep& keep);

  bool empty() const { return m_width == 0; }
  int width() const { return m_width; }
  int height() const { return m_height; }
  int channels() const { return m_channels; }
  Precision precision() const { return m_precision; }
  int tile_size() const { return m_tile; }
  int tiles_x() const { return m_tiles_x; }
  int tiles_y() const { return m_tiles_y; }
  std::size_t tiles() const { return m_index.size(); }
  std::size_t tiles_kept() const { return m_kept; }
  // Tile (tx, ty)'s row in compact(), or -1 where it is not stored.
  int index(int tx, int ty) const {
    return m_index[std::size_t(ty) * std::size_t(m_tiles_x) + std::size_t(tx)];
  }
  // The first stored tile at or after tile row ty (tiles_kept() past the last): the rows of
  // compact() that tile rows [ty0, ty1) hold are [first_kept(ty0), first_kept(ty1)).
  int first_kept(int ty) const { return m_row_start[std::size_t(ty)]; }
  // tile_size^2 wide, tiles_kept() high (empty when none is kept), the map's precision.
  const Map& compact() const { return m_compact; }
  std::size_t byte_size() const;  // the stored tiles and the index
  Map dense() const;              // the whole map, zero where a tile is not stored

 private:
  void copy_tiles(const std::uint8_t* from, std::uint8_t* to, bool to_compact) const;

  int m_width = 0, m_height = 0, m_channels = 0, m_tile = 0, m_tiles_x = 0, m_tiles_y = 0;
  Precision m_precision = Precision::f32;
  std::size_t m_kept = 0;
  std::vector<int> m_index;      // per tile, row-major
  std::vector<int> m_row_start;  // per tile row and one past the last
  Map m_compact;
};

}  // namespace furrow::map
