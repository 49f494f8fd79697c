// OpenEXR reading and writing of host maps, with named layers and provenance attributes.
//
// Windows: furrow's maps cover an EXR file's data window. On reading, a data window unlike the
// display window is read as it is (the map is the data window's size) and the windows are
// returned in ExrLayout; writing uses them when given, else both windows are the map's size.
//
// Layers: a layer named "s1" with 4 channels is stored as channels s1.x s1.y s1.z s1.w
// (1 channel: s1.x; 2: .x .y; 3: .x .y .z). The unnamed layer "" is stored as R G B A
// (1 channel: Y). Reading a layer accepts those names and, for the unnamed layer, also
// X Y Z (W) and single-channel files of any name. A named layer also accepts s1.R s1.G s1.B
// s1.A, s1.X .. s1.W and s1.Y (s1.A), as other tools write them. A layer's channel count is
// the run of those names present from the first (R G without B: 2 channels).
// Luminance/chroma files (Y RY BY) are refused rather than read as grey.
//
// Multi-part files: the first part is read unless a part name is given. Deep parts are refused
// with a clear InputError. Subsampled channels are refused.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/map/map_info.hpp"
#include "furrow/map/tile_grid.hpp"

namespace furrow::map {

enum class ExrCompression { none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab };
const char* to_string(ExrCompression c);
// Parses the lower-case names above; throws UsageError naming the value otherwise.
ExrCompression parse_exr_compression(const std::string& text);
// True when the codec reproduces half and float values exactly.
bool is_lossless(ExrCompression c);

struct ExrWriteOptions {
  Precision precision = Precision::f32;              // stored channel type (half or float)
  ExrCompression compression = ExrCompression::zip;  // lossless default
  bool tiled = false;
  int tile_width = 64, tile_height = 64;
  int threads = 0;                                // OpenEXR codec threads; 0 = the global setting
  std::map<std::string, std::string> attributes;  // provenance, written as string attributes
  // Optional windows; default: both are (0,0)-(w-1,h-1).
  bool has_windows = false;
  Box2i data_window, display_window;
};

struct NamedLayer {
  std::string name;  // "" for the main RGBA layer
  Map map;
};

struct ExrLayout {
  Box2i data_window, display_window;
  std::map<std::string, std::string> attributes;  // string attributes found in the header
};

// Writes all layers (all the same size) into one single-part EXR file, through a temporary file
// renamed into place. Throws OutputError naming the file on failure, InputError on layers of
// different sizes or bad names.
void write_exr(const std::string& path, const std::vector<NamedLayer>& layers,
               const ExrWriteOptions& options = {});
inline void write_exr(const std::string& path, const Map& map,
                      const ExrWriteOptions& options = {}) {
  write_exr(path, {NamedLayer{"", map}}, options);
}

// Reads the named layers (each into a map of the given precision with as many channels as the
// layer has, at most 4). Throws InputError naming the file and the missing layer or channels.
std::vector<NamedLayer> read_exr_layers(const std::string& path,
                                        const std::vector<std::string>& layer_names,
                                        Precision precision = Precision::f32,
                                        ExrLayout* layout = nullptr,
                                        const std::string& part_name = "");
Map read_exr(const std::string& path, const std::string& layer_name = "",
             Precision precision = Precision::f32, ExrLayout* layout = nullptr);

// The layer names present in a file ("" for the main layer), in file order.
std::vector<std::string> list_exr_layers(const std::string& path);

// An EXR file's main layer read in row ranges (of its data window, 0-based), so that a band
// of a large map is decoded when it is needed. Thread-safe.
class ExrRowReader {
 public:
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

// A tiled EXR file written tile by tile as the tiles are computed (so that encoding overlaps
// device work), in any order, from several threads. Declared layers (name, channels) are
// written from full-size maps of options.precision; the file appears under its name at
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

// Sets OpenEXR's global codec thread count (part of the shared --threads budget).
void set_exr_threads(int threads);

}  // namespace furrow::map
