// What `furrow info` tells of a map file: size, channels and their types, windows, tiling,
// compression and per-channel value ranges. Works for EXR, PNG and JPEG.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace furrow::map {

struct Box2i {
  int min_x = 0, min_y = 0, max_x = -1, max_y = -1;  // inclusive, as OpenEXR's windows
  int width() const { return max_x - min_x + 1; }
  int height() const { return max_y - min_y + 1; }
};

struct ChannelInfo {
  std::string name;  // e.g. "R", "s1.x"
  std::string type;  // "half", "float", "uint", "uint8", "uint16"
  int x_sampling = 1, y_sampling = 1;
  // Value range over the data window; NaN and infinities are counted, not ranged.
  double min = 0.0, max = 0.0;
  long long nan_count = 0, inf_count = 0;
};

struct PartInfo {
  std::string name;  // the part's name, empty for single-part files
  std::string type;  // "scanlineimage", "tiledimage", "deepscanline", "deeptile"
  Box2i data_window, display_window;
  std::string compression;  // "none", "zip", "piz", ... ("png", "jpeg" for those formats)
  bool tiled = false;
  int tile_width = 0, tile_height = 0;
  std::string tile_levels;  // "one level", "mipmap", "ripmap"
  std::string line_order;
  std::vector<ChannelInfo> channels;
  std::map<std::string, std::string> attributes;  // other string-valued attributes (provenance)
  bool supported = true;  // false for parts furrow refuses to read (deep data)
  std::string unsupported_why;
};

struct MapInfo {
  std::string path;
  std::string format;  // "exr", "png", "jpeg"
  int bit_depth = 0;   // PNG/JPEG bits per channel; 0 for EXR
  std::vector<PartInfo> parts;
};

// Reads headers and pixels (for the ranges); throws InputError naming the file on a missing,
// truncated, corrupt or unknown file.
MapInfo inspect_map(const std::string& path);

// Human-readable multi-line report, as `furrow info` prints it.
std::string format_map_info(const MapInfo& info);

}  // namespace furrow::map
