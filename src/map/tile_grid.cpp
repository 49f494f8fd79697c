#include "furrow/map/tile_grid.hpp"

#include <algorithm>
#include <string>

#include "furrow/error.hpp"

namespace furrow::map {

TileGrid::TileGrid(int width, int height, int tile_size, int halo)
    : TileGrid(width, height, tile_size, tile_size, halo) {}

TileGrid::TileGrid(int width, int height, int tile_width, int tile_height, int halo)
    : m_width(width),
      m_height(height),
      m_tile_width(tile_width),
      m_tile_height(tile_height),
      m_halo(halo) {
  if (width <= 0 || height <= 0 || tile_width <= 0 || tile_height <= 0 || halo < 0)
    throw InputError("map::TileGrid(): got a " + std::to_string(width) + "x" +
                     std::to_string(height) + " map, tiles of " + std::to_string(tile_width) + "x" +
                     std::to_string(tile_height) + " and halo " + std::to_string(halo) +
                     "; expected positive sizes and a halo >= 0");
  m_columns = (width + tile_width - 1) / tile_width;
  m_rows = (height + tile_height - 1) / tile_height;
}

TileGrid TileGrid::bands(int width, int height, int tile_size, int halo) {
  const long long texels = (long long)tile_size * tile_size;
  const int rows = int(std::max<long long>(1, texels / std::max(1, width)));
  return TileGrid(width, height, width, std::min(rows, std::max(1, height)), halo);
}

Tile TileGrid::tile(int index) const {
  if (index < 0 || std::size_t(index) >= size())
    throw InternalError("map::TileGrid::tile(): index " + std::to_string(index) + " outside 0.." +
                        std::to_string(size() - 1));
  Tile t;
  t.index = index;
  const int i = index % m_columns, j = index / m_columns;
  t.core.x = i * m_tile_width;
  t.core.y = j * m_tile_height;
  t.core.width = std::min(m_tile_width, m_width - t.core.x);
  t.core.height = std::min(m_tile_height, m_height - t.core.y);
  const int x0 = std::max(0, t.core.x - m_halo), y0 = std::max(0, t.core.y - m_halo);
  const int x1 = std::min(m_width, t.core.x + t.core.width + m_halo);
  const int y1 = std::min(m_height, t.core.y + t.core.height + m_halo);
  t.halo = Rect{x0, y0, x1 - x0, y1 - y0};
  return t;
}

std::vector<Tile> TileGrid::tiles() const {
  std::vector<Tile> out;
  out.reserve(size());
  for (std::size_t i = 0; i < size(); ++i) out.push_back(tile(int(i)));
  return out;
}

std::size_t TileGrid::max_halo_area() const {
  std::size_t best = 0;
  for (std::size_t i = 0; i < size(); ++i) best = std::max(best, tile(int(i)).halo.area());
  return best;
}

}  // namespace furrow::map
