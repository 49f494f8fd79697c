// Reading any supported map file (EXR, PNG 8/16 bit, JPEG) and writing PNG previews.
//
// PNG/JPEG values are normalized to [0, 1]. A normal map stored in RGB encodes n = 2c - 1:
// read it with `Encoding::normal` to get the decoded vectors; displacement maps are grey.
#pragma once

#include <string>

#include "furrow/map/map.hpp"

namespace furrow::map {

enum class Encoding {
  value,   // the stored values, PNG/JPEG scaled to [0, 1]
  normal,  // RGB -> n = 2c - 1 (PNG/JPEG only; EXR normals are stored as they are)
};

enum class FileFormat { exr, png, jpeg };
// By magic bytes; throws InputError naming the file when unknown, missing or empty.
FileFormat detect_format(const std::string& path);

// Reads the file (EXR: the main layer) into a float map. Throws InputError naming the file.
Map read_image(const std::string& path, Encoding encoding = Encoding::value);

// Writes an 8- or 16-bit PNG of 1 to 4 channels; values are clamped to [0, 1] (Encoding::normal
// maps n to c = (n + 1) / 2 first). Temporary file renamed into place.
void write_png(const std::string& path, const Map& map, int bit_depth = 8,
               Encoding encoding = Encoding::value);

}  // namespace furrow::map
