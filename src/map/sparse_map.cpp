#include "furrow/map/sparse_map.hpp"

#include <algorithm>
#include <cstring>

#include "furrow/error.hpp"

namespace furrow::map {

SparseMap::SparseMap(const Map& m, int tile_size, const Keep& keep)
    : m_width(m.width()),
      m_height(m.height()),
      m_channels(m.channels()),
      m_tile(tile_size),
      m_precision(m.precision()) {
  if (m.empty()) throw InternalError("map::SparseMap(): an empty map");
  if (tile_size < 1)
    throw InternalError("map::SparseMap(): tile size " + std::to_string(tile_size) +
                        ", expected 1 or more");
  m_tiles_x = (m_width + m_tile - 1) / m_tile;
  m_tiles_y = (m_height + m_tile - 1) / m_tile;
  m_index.assign(std::size_t(m_tiles_x) * std::size_t(m_tiles_y), -1);
  m_row_start.assign(std::size_t(m_tiles_y) + 1, 0);
  for (int ty = 0; ty < m_tiles_y; ++ty) {
    m_row_start[std::size_t(ty)] = int(m_kept);
    for (int tx = 0; tx < m_tiles_x; ++tx) {
      const Rect r{tx * m_tile, ty * m_tile, std::min(m_tile, m_width - tx * m_tile),
                   std::min(m_tile, m_height - ty * m_tile)};
      if (keep(m, r))
        m_index[std::size_t(ty) * std::size_t(m_tiles_x) + std::size_t(tx)] = int(m_kept++);
    }
  }
  m_row_start[std::size_t(m_tiles_y)] = int(m_kept);
  if (m_kept == 0) return;
  m_compact = Map(m_tile * m_tile, int(m_kept), m_channels, m_precision);
  copy_tiles(static_cast<const std::uint8_t*>(m.data()),
             static_cast<std::uint8_t*>(m_compact.data()), true);
}

// Every stored tile's rows between the dense map and compact(), one way or the other.
void SparseMap::copy_tiles(const std::uint8_t* from, std::uint8_t* to, bool to_compact) const {
  const std::size_t texel = std::size_t(m_channels) * bytes_per_channel(m_precision);
  for (int ty = 0; ty < m_tiles_y; ++ty)
    for (int tx = 0; tx < m_tiles_x; ++tx) {
      const int k = index(tx, ty);
      if (k < 0) continue;
      const int x0 = tx * m_tile, y0 = ty * m_tile;
      const int w = std::min(m_tile, m_width - x0), h = std::min(m_tile, m_height - y0);
      for (int y = 0; y < h; ++y) {
        const std::size_t dense =
            (std::size_t(y0 + y) * std::size_t(m_width) + std::size_t(x0)) * texel;
        const std::size_t stored =
            (std::size_t(k) * std::size_t(m_tile) + std::size_t(y)) * std::size_t(m_tile) * texel;
        if (to_compact)
          std::memcpy(to + stored, from + dense, std::size_t(w) * texel);
        else
          std::memcpy(to + dense, from + stored, std::size_t(w) * texel);
      }
    }
}

std::size_t SparseMap::byte_size() const {
  return m_compact.byte_size() + (m_index.size() + m_row_start.size()) * sizeof(int);
}

Map SparseMap::dense() const {
  if (empty()) return Map();
  Map out(m_width, m_height, m_channels, m_precision);
  if (m_kept > 0)
    copy_tiles(static_cast<const std::uint8_t*>(m_compact.data()),
               static_cast<std::uint8_t*>(out.data()), false);
  return out;
}

}  // namespace furrow::map
