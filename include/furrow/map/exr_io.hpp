// OpenEXR reading and writing of whole host maps, with named layers and provenance attributes.
// Bands of rows are read by ExrRowReader (exr_row_reader.hpp), tiles written as they are
// computed by ExrTileWriter (exr_tile_writer.hpp); both name channels as described here.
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
#include <string>
#include <vector>

#include "furrow/map/exr_compression.hpp"
#include "furrow/map/map.hpp"
#include "furrow/map/map_info.hpp"

namespace furrow::map {

struct ExrWriteOptions {
  Precision precision = Precision::f32;              // stored channel type (half or float)
  ExrCompression compression = ExrCompression::zip;  // lossless default
  // zlib's level (1 fastest .. 9 smallest) for zip and zips; 0: OpenEXR's default (4 in 3.1).
  int zip_level = 0;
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
  bool all_half = false;                          // every channel read is stored as half
};

// Writes all layers (all the same size) into one single-part EXR file, through a temporary file
// renamed into place. Throws OutputError naming the file on failure, InputError on layers of
// different sizes or bad names.
// A map in another precision than the file's is converted a band of rows at a time (no copy
// of the whole map).
void write_exr(const std::string& path, const std::vector<NamedLayer>& layers,
               const ExrWriteOptions& options = {});
void write_exr(const std::string& path, const Map& map, const ExrWriteOptions& options = {});
// The same over maps the caller keeps (written without copying them).
struct LayerView {
  std::string name;  // "" for the main RGBA layer
  const Map* map = nullptr;
};
void write_exr(const std::string& path, const std::vector<LayerView>& layers,
               const ExrWriteOptions& options = {});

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
// The string attributes of the file's first part (its provenance), the header only read.
std::map<std::string, std::string> read_exr_attributes(const std::string& path);

// Sets OpenEXR's global codec thread count (part of the shared --threads budget).
void set_exr_threads(int threads);

}  // namespace furrow::map
