#include "furrow/map/map_info.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledInputPart.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "exr_header.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"

namespace furrow::map {

namespace {

const char* const k_fn = "map::inspect_map()";

// Running range of one channel; NaN and infinities are counted apart.
struct RangeAccumulator {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  long long nan_count = 0, inf_count = 0;

  void add(float v) {
    if (std::isnan(v)) {
      ++nan_count;
    } else if (std::isinf(v)) {
      ++inf_count;
    } else {
      min = std::min(min, double(v));
      max = std::max(max, double(v));
    }
  }
  void store(ChannelInfo& c) const {
    const bool any = min <= max;
    c.min = any ? min : 0.0;
    c.max = any ? max : 0.0;
    c.nan_count = nan_count;
    c.inf_count = inf_count;
  }
};

const char* pixel_type_name(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT:
      return "uint";
    case Imf::HALF:
      return "half";
    case Imf::FLOAT:
      return "float";
    default:
      return "unknown";
  }
}

std::string compression_name(Imf::Compression c) {
  if (int(c) >= 0 && int(c) < int(Imf::NUM_COMPRESSION_METHODS)) {
    // ExrCompression mirrors Imf::Compression value for value (static_asserts in exr_io.cpp).
    return to_string(ExrCompression(int(c)));
  }
  return "unknown (" + std::to_string(int(c)) + ")";
}

const char* line_order_name(Imf::LineOrder o) {
  switch (o) {
    case Imf::INCREASING_Y:
      return "increasing y";
    case Imf::DECREASING_Y:
      return "decreasing y";
    case Imf::RANDOM_Y:
      return "random y";
    default:
      return "unknown";
  }
}

const char* level_mode_name(Imf::LevelMode m) {
  switch (m) {
    case Imf::ONE_LEVEL:
      return "one level";
    case Imf::MIPMAP_LEVELS:
      return "mipmap";
    case Imf::RIPMAP_LEVELS:
      return "ripmap";
    default:
      return "unknown";
  }
}

Box2i from_imath(const Imath::Box2i& b) {
  return Box2i{b.min.x, b.min.y, b.max.x, b.max.y};
}

// Reads level 0 of a flat part in strips of rows, every channel as float, and ranges it.
void range_exr_part(Imf::MultiPartInputFile& file, int part, PartInfo& info) {
  const Imf::Header& header = file.header(part);
  const Imath::Box2i dw = header.dataWindow();
  const int width = dw.max.x - dw.min.x + 1;
  int strip = 64;
  if (header.hasTileDescription()) {
    const int th = std::max(1, int(header.tileDescription().ySize));
    strip = std::max(1, (strip + th - 1) / th) * th;
  }
  std::vector<std::string> names;
  std::vector<int> xs, ys;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    names.emplace_back(it.name());
    xs.push_back(std::max(1, it.channel().xSampling));
    ys.push_back(std::max(1, it.channel().ySampling));
    // Strips start on rows every subsampled channel holds.
    strip = std::lcm(strip, ys.back());
  }
  std::vector<RangeAccumulator> ranges(names.size());
  std::vector<std::vector<float>> buffers(names.size());
  Imf::InputPart in(file, part);
  for (long long y0 = dw.min.y; y0 <= dw.max.y; y0 += strip) {
    const int y1 = int(std::min<long long>(y0 + strip - 1, dw.max.y));
    Imf::FrameBuffer fb;
    std::vector<std::size_t> counts(names.size());
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::size_t nx = std::size_t(width / xs[c]);
      // Rows y of the strip with y % ys == 0; y0 is such a row.
      const std::size_t rows = std::size_t((y1 - int(y0)) / ys[c] + 1);
      counts[c] = nx * rows;
      buffers[c].assign(counts[c], 0.0f);
      fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, buffers[c].data(),
                                           Imath::V2i(dw.min.x, int(y0)), width, y1 - int(y0) + 1,
                                           sizeof(float), nx * sizeof(float), xs[c], ys[c]));
    }
    in.setFrameBuffer(fb);
    in.readPixels(int(y0), y1);
    for (std::size_t c = 0; c < names.size(); ++c) {
      for (std::size_t i = 0; i < counts[c]; ++i) ranges[c].add(buffers[c][i]);
    }
  }
  for (std::size_t c = 0; c < names.size(); ++c) ranges[c].store(info.channels[c]);
}

// The levels below 0 of a tiled part, read (their first channel: a tile's chunk holds every
// channel, so each chunk is read and decompressed). The ranges are level 0's; without this, a
// file cut inside its lower levels was described as whole. A file of its own: a part that an
// InputPart has opened cannot be opened again as a TiledInputPart (OpenEXR casts the one it
// holds).
void read_lower_levels(const std::string& path, int part) {
  Imf::MultiPartInputFile file(path.c_str());
  Imf::TiledInputPart in(file, part);
  const Imf::ChannelList& channels = file.header(part).channels();
  if (channels.begin() == channels.end()) return;
  const std::string first = channels.begin().name();
  const bool mipmap = in.levelMode() == Imf::MIPMAP_LEVELS;
  for (int ly = 0; ly < in.numYLevels(); ++ly)
    for (int lx = 0; lx < in.numXLevels(); ++lx) {
      if ((lx == 0 && ly == 0) || (mipmap && lx != ly)) continue;
      const Imath::Box2i dw = in.dataWindowForLevel(lx, ly);
      const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1);
      const std::size_t h = std::size_t(dw.max.y - dw.min.y + 1);
      std::vector<float> level(w * h);
      Imf::FrameBuffer fb;
      fb.insert(first,
                Imf::Slice::Make(Imf::FLOAT, level.data(), dw, sizeof(float), w * sizeof(float)));
      in.setFrameBuffer(fb);
      in.readTiles(0, in.numXTiles(lx) - 1, 0, in.numYTiles(ly) - 1, lx, ly);
    }
}

MapInfo inspect_exr(const std::string& path) {
  MapInfo info;
  info.path = path;
  info.format = "exr";
  detail::check_exr_file("map::inspect_map()", path);
  try {
    Imf::MultiPartInputFile file(path.c_str());
    for (int p = 0; p < file.parts(); ++p) {
      const Imf::Header& h = file.header(p);
      PartInfo part;
      part.name = h.hasName() ? h.name() : std::string();
      part.tiled = h.hasTileDescription();
      part.type = h.hasType() ? h.type() : (part.tiled ? Imf::TILEDIMAGE : Imf::SCANLINEIMAGE);
      part.data_window = from_imath(h.dataWindow());
      part.display_window = from_imath(h.displayWindow());
      part.compression = compression_name(h.compression());
      part.line_order = line_order_name(h.lineOrder());
      if (part.tiled) {
        const Imf::TileDescription& td = h.tileDescription();
        part.tile_width = int(td.xSize);
        part.tile_height = int(td.ySize);
        part.tile_levels = level_mode_name(td.mode);
      }
      for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
        ChannelInfo c;
        c.name = it.name();
        c.type = pixel_type_name(it.channel().type);
        c.x_sampling = it.channel().xSampling;
        c.y_sampling = it.channel().ySampling;
        part.channels.push_back(c);
      }
      for (auto it = h.begin(); it != h.end(); ++it) {
        const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
        const std::string key = it.name();
        if (s != nullptr && key != "name" && key != "type") part.attributes[key] = s->value();
      }
      if (Imf::isDeepData(part.type)) {
        part.supported = false;
        part.unsupported_why =
            "deep data (" + part.type + ") is not read by furrow; no value ranges";
      } else {
        range_exr_part(file, p, part);
        if (part.tiled && h.tileDescription().mode != Imf::ONE_LEVEL) read_lower_levels(path, p);
      }
      info.parts.push_back(std::move(part));
    }
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(std::string(k_fn) + ": '" + path +
                     "' declares more pixels than fit in memory (corrupt file?)");
  } catch (const std::exception& e) {
    throw InputError(std::string(k_fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
  return info;
}

MapInfo inspect_raster(const std::string& path, FileFormat format) {
  MapInfo info;
  info.path = path;
  info.format = format == FileFormat::png ? "png" : "jpeg";
  info.bit_depth = 8;
  if (format == FileFormat::png) {
    // IHDR is the first chunk: 8-byte signature, length, "IHDR", width, height, bit depth.
    std::ifstream in(path, std::ios::binary);
    unsigned char head[25] = {0};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    if (!in || std::string(reinterpret_cast<const char*>(head + 12), 4) != "IHDR") {
      throw InputError(std::string(k_fn) + ": '" + path +
                       "' is a truncated or corrupt PNG file: no IHDR chunk at its start");
    }
    info.bit_depth = head[24];
  }
  const Map map = read_image(path);
  PartInfo part;
  part.type = "image";
  part.data_window = Box2i{0, 0, map.width() - 1, map.height() - 1};
  part.display_window = part.data_window;
  part.compression = info.format;
  static const char* const k_names[4][4] = {
      {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  std::vector<RangeAccumulator> ranges(std::size_t(map.channels()));
  const float* v = map.f32();
  for (std::size_t i = 0; i < map.value_count(); ++i) {
    ranges[i % std::size_t(map.channels())].add(v[i]);
  }
  for (int c = 0; c < map.channels(); ++c) {
    ChannelInfo ch;
    ch.name = k_names[map.channels() - 1][c];
    ch.type = info.bit_depth == 16 ? "uint16" : "uint8";
    ranges[std::size_t(c)].store(ch);
    part.channels.push_back(ch);
  }
  info.parts.push_back(std::move(part));
  return info;
}

std::string box_text(const Box2i& b) {
  return "(" + std::to_string(b.min_x) + ", " + std::to_string(b.min_y) + ") - (" +
         std::to_string(b.max_x) + ", " + std::to_string(b.max_y) + "), " +
         std::to_string(b.width()) + " x " + std::to_string(b.height());
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

MapInfo inspect_map(const std::string& path) {
  const FileFormat format = detect_format(path);
  return format == FileFormat::exr ? inspect_exr(path) : inspect_raster(path, format);
}

std::string format_map_info(const MapInfo& info) {
  std::ostringstream out;
  out << info.path << ": " << info.format;
  if (info.bit_depth > 0) out << ", " << info.bit_depth << " bits per channel";
  if (info.parts.size() != 1) out << ", " << info.parts.size() << " parts";
  out << "\n";
  for (std::size_t p = 0; p < info.parts.size(); ++p) {
    const PartInfo& part = info.parts[p];
    std::string indent = "  ";
    if (info.parts.size() > 1) {
      out << "  part " << p;
      if (!part.name.empty()) out << " '" << part.name << "'";
      out << ": " << part.type << "\n";
      indent = "    ";
    } else if (info.format == "exr") {
      out << indent << "type: " << part.type << "\n";
    }
    out << indent << "size: " << part.data_window.width() << " x " << part.data_window.height()
        << "\n";
    if (info.format == "exr") {
      out << indent << "data window: " << box_text(part.data_window) << "\n";
      out << indent << "display window: " << box_text(part.display_window) << "\n";
      out << indent << "compression: " << part.compression << ", line order: " << part.line_order
          << "\n";
      if (part.tiled) {
        out << indent << "tiles: " << part.tile_width << " x " << part.tile_height << ", "
            << part.tile_levels << "\n";
      }
    }
    if (!part.supported) out << indent << "unsupported: " << part.unsupported_why << "\n";
    std::size_t name_width = 4;
    for (const ChannelInfo& c : part.channels) name_width = std::max(name_width, c.name.size());
    out << indent << "channels (" << part.channels.size() << "):\n";
    for (const ChannelInfo& c : part.channels) {
      out << indent << "  " << c.name << std::string(name_width - c.name.size() + 2, ' ') << c.type
          << std::string(c.type.size() < 6 ? 6 - c.type.size() + 1 : 1, ' ');
      if (c.x_sampling != 1 || c.y_sampling != 1) {
        out << "sampling " << c.x_sampling << " x " << c.y_sampling << "  ";
      }
      if (part.supported) {
        out << "min " << number(c.min) << "  max " << number(c.max);
        if (c.nan_count > 0) out << "  NaN " << c.nan_count;
        if (c.inf_count > 0) out << "  inf " << c.inf_count;
      }
      out << "\n";
    }
    if (!part.attributes.empty()) {
      out << indent << "attributes:\n";
      for (const auto& [key, value] : part.attributes) {
        std::string shown = value;
        // Multi-line values (command histories) stay under their key.
        for (std::size_t at = shown.find('\n'); at != std::string::npos;
             at = shown.find('\n', at + 1)) {
          shown.insert(at + 1, indent + std::string(key.size() + 5, ' '));
        }
        out << indent << "  " << key << " = " << shown << "\n";
      }
    }
  }
  return out.str();
}

}  // namespace furrow::map
