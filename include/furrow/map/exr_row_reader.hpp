// An EXR file's main layer read in row ranges, so that a band of a large map is decoded when it
// is needed (the banded extraction). Channel names are read as exr_io.hpp describes.
#pragma once

#include <memory>
#include <string>

#include "furrow/map/map.hpp"

namespace furrow::map {

// Rows are of the file's data window, 0-based. Thread-safe.
class ExrRowReader {
 public:
  // Throws InputError naming the file when it is missing, not an EXR file, deep, without a main
  // layer or subsampled.
  explicit ExrRowReader(const std::string& path);
  ~ExrRowReader();
  int width() const;
  int height() const;
  int channels() const;
  // Rows [y0, y1) as a float map of width x (y1 - y0).
  Map read_rows(int y0, int y1);

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace furrow::map
