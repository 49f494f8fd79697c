// The one tile grid that every layer uses: a map of width x height texels cut into tiles of at
// most tile_size x tile_size (or tile_width x tile_height), each with a halo of `halo` texels on
// every side, clipped to the map. Ops that need neighbours (the blur) read a tile's halo rectangle
// and write its core; ops that do not use halo 0. Tiles are listed row by row, so tile (i, j) has
// index j * columns + i.
#pragma once

#include <cstddef>
#include <vector>

namespace furrow::map {

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;  // texels; x, y the top-left corner
  std::size_t area() const { return std::size_t(width) * std::size_t(height); }
  bool operator==(const Rect& o) const {
    return x == o.x && y == o.y && width == o.width && height == o.height;
  }
};

struct Tile {
  int index = 0;
  Rect core;  // the texels this tile produces; the cores partition the map
  Rect halo;  // core grown by the halo on every side, clipped to the map
};

class TileGrid {
 public:
  // Throws InputError when a size is not positive or the halo is negative.
  TileGrid(int width, int height, int tile_size, int halo = 0);
  // Tiles of tile_width x tile_height (bands: tile_width = width, so that each tile and its
  // halo are contiguous rows of the map, which zero-copy devices use in place).
  TileGrid(int width, int height, int tile_width, int tile_height, int halo);
  // Full-width bands holding about tile_size^2 texels each (at least one row).
  static TileGrid bands(int width, int height, int tile_size, int halo = 0);

  int width() const { return m_width; }
  int height() const { return m_height; }
  int tile_width() const { return m_tile_width; }
  int tile_height() const { return m_tile_height; }
  int halo() const { return m_halo; }
  int columns() const { return m_columns; }
  int rows() const { return m_rows; }
  std::size_t size() const { return std::size_t(m_columns) * std::size_t(m_rows); }
  Tile tile(int index) const;
  std::vector<Tile> tiles() const;
  // The largest halo rectangle of any tile, for sizing reusable device buffers.
  std::size_t max_halo_area() const;

 private:
  int m_width, m_height, m_tile_width, m_tile_height, m_halo, m_columns, m_rows;
};

}  // namespace furrow::map
