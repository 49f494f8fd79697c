#include "exr_header.hpp"

#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTileDescription.h>

#include <fstream>
#include <set>

#include "exr_channels.hpp"
#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"

namespace furrow::map::detail {

// ExrCompression mirrors Imf::Compression value for value, so conversions are casts.
static_assert(int(ExrCompression::none) == Imf::NO_COMPRESSION);
static_assert(int(ExrCompression::rle) == Imf::RLE_COMPRESSION);
static_assert(int(ExrCompression::zips) == Imf::ZIPS_COMPRESSION);
static_assert(int(ExrCompression::zip) == Imf::ZIP_COMPRESSION);
static_assert(int(ExrCompression::piz) == Imf::PIZ_COMPRESSION);
static_assert(int(ExrCompression::pxr24) == Imf::PXR24_COMPRESSION);
static_assert(int(ExrCompression::b44) == Imf::B44_COMPRESSION);
static_assert(int(ExrCompression::b44a) == Imf::B44A_COMPRESSION);
static_assert(int(ExrCompression::dwaa) == Imf::DWAA_COMPRESSION);
static_assert(int(ExrCompression::dwab) == Imf::DWAB_COMPRESSION);

namespace {

// Attributes OpenEXR writes itself; a provenance entry under one of these names would clash.
const std::set<std::string> k_reserved_attributes = {"channels",
                                                     "compression",
                                                     "dataWindow",
                                                     "displayWindow",
                                                     "lineOrder",
                                                     "pixelAspectRatio",
                                                     "screenWindowCenter",
                                                     "screenWindowWidth",
                                                     "tiles",
                                                     "name",
                                                     "type",
                                                     "version",
                                                     "chunkCount",
                                                     "maxSamplesPerPixel",
                                                     "view",
                                                     "multiView"};

std::string box_text(const Box2i& b) {
  return "(" + std::to_string(b.min_x) + ", " + std::to_string(b.min_y) + ") - (" +
         std::to_string(b.max_x) + ", " + std::to_string(b.max_y) + ")";
}

Imath::Box2i to_imath(const Box2i& b) {
  return Imath::Box2i(Imath::V2i(b.min_x, b.min_y), Imath::V2i(b.max_x, b.max_y));
}

}  // namespace

void check_exr_file(const char* fn, const std::string& path) {
  require_input_file(fn, path);
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  if (!in) {
    throw InputError(std::string(fn) + ": '" + path + "' is " +
                     (in.gcount() == 0 ? "empty" : "too short to be an OpenEXR file") +
                     ", expected an OpenEXR file");
  }
  if (magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01) {
    throw InputError(std::string(fn) + ": '" + path +
                     "' is not an OpenEXR file (expected the magic bytes 76 2f 31 01)");
  }
}

Imf::Header make_header(const char* fn, const std::string& path, int width, int height,
                        const ExrWriteOptions& options) {
  Box2i data_window{0, 0, width - 1, height - 1};
  Box2i display_window = data_window;
  if (options.has_windows) {
    data_window = options.data_window;
    display_window = options.display_window;
    if (data_window.width() != width || data_window.height() != height) {
      throw InputError(std::string(fn) + ": data window " + box_text(data_window) + " for '" +
                       path + "' is " + std::to_string(data_window.width()) + " x " +
                       std::to_string(data_window.height()) + ", expected the maps' size " +
                       std::to_string(width) + " x " + std::to_string(height));
    }
    if (display_window.width() < 1 || display_window.height() < 1) {
      throw InputError(std::string(fn) + ": display window " + box_text(display_window) + " for '" +
                       path + "' is empty; expected max >= min");
    }
  }
  if (options.tiled && (options.tile_width < 1 || options.tile_height < 1)) {
    throw UsageError(std::string(fn) + ": tile size " + std::to_string(options.tile_width) + " x " +
                     std::to_string(options.tile_height) + " for '" + path + "' is not positive");
  }
  if (options.zip_level < 0 || options.zip_level > 9) {
    throw UsageError(std::string(fn) + ": zip level " + std::to_string(options.zip_level) +
                     " for '" + path + "', expected 1 to 9 (0: OpenEXR's default)");
  }
  if (options.threads < 0) {
    throw UsageError(std::string(fn) + ": " + std::to_string(options.threads) +
                     " codec threads for '" + path + "', expected 0 (global setting) or more");
  }

  Imf::Header header(to_imath(display_window), to_imath(data_window), 1.0f, Imath::V2f(0, 0), 1.0f,
                     Imf::INCREASING_Y, Imf::Compression(int(options.compression)));
  if (options.zip_level > 0) header.zipCompressionLevel() = options.zip_level;
  for (const auto& [key, value] : options.attributes) {
    if (key.empty() || k_reserved_attributes.count(key) != 0) {
      throw InputError(std::string(fn) + ": attribute name " + quoted(key) + " for '" + path +
                       "' is " + (key.empty() ? "empty" : "reserved by OpenEXR") +
                       "; expected a name like 'furrow:version'");
    }
    header.insert(key, Imf::StringAttribute(value));
  }
  if (options.tiled) {
    header.setTileDescription(Imf::TileDescription(unsigned(options.tile_width),
                                                   unsigned(options.tile_height), Imf::ONE_LEVEL));
  }
  return header;
}

Box2i from_imath(const Imath::Box2i& b) {
  return Box2i{b.min.x, b.min.y, b.max.x, b.max.y};
}

Imf::PixelType pixel_type(Precision p) {
  return p == Precision::f16 ? Imf::HALF : Imf::FLOAT;
}

}  // namespace furrow::map::detail
