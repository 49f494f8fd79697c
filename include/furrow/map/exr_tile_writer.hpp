// A tiled EXR file written tile by tile as the tiles are computed, so that encoding overlaps
// device work. Layers are named as exr_io.hpp describes.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "furrow/map/exr_io.hpp"
#include "furrow/map/map.hpp"
#include "furrow/map/tile_grid.hpp"

namespace furrow::map {

// Tiles arrive in any order, from several threads. Declared layers (name, channels) are
// written from full-size maps of any precision, stored as options.precision (converted here,
// float rounded to the nearest half); the file appears under its name at
// commit(), once every tile is written; without commit() nothing does.
class ExrTileWriter {
 public:
  ExrTileWriter(const std::string& path, int width, int height,
                std::vector<std::pair<std::string, int>> layers, const ExrWriteOptions& options);
  ~ExrTileWriter();
  ExrTileWriter(const ExrTileWriter&) = delete;
  ExrTileWriter& operator=(const ExrTileWriter&) = delete;
  // Records that rect r of `maps` (full-size, one per layer) is final, and encodes every file
  // tile that is now complete. Throws OutputError on a write failure.
  void write(const Rect& r, const std::vector<const Map*>& maps);
  // The same from maps holding only rect r (r.width x r.height), which must cover whole file
  // tiles (a band whose rows are a multiple of the file's tile height, or reach the bottom).
  void write_local(const Rect& r, const std::vector<const Map*>& maps);
  void commit();

 private:
  void write_from(const Rect& r, const std::vector<const Map*>& maps, const Rect& held);
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace furrow::map
