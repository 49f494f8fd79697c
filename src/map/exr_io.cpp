#include "furrow/map/exr_io.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "input_file.hpp"

namespace furrow::map {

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

constexpr ExrCompression k_all_compressions[] = {
    ExrCompression::none, ExrCompression::rle,   ExrCompression::zips, ExrCompression::zip,
    ExrCompression::piz,  ExrCompression::pxr24, ExrCompression::b44,  ExrCompression::b44a,
    ExrCompression::dwaa, ExrCompression::dwab};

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

const char* const k_xyzw[] = {"x", "y", "z", "w"};
const char* const k_rgba[] = {"R", "G", "B", "A"};

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

std::string layer_label(const std::string& layer) {
  return layer.empty() ? std::string("main layer (R G B A, X Y Z W, Y or one channel)")
                       : "layer " + quoted(layer);
}

std::string box_text(const Box2i& b) {
  return "(" + std::to_string(b.min_x) + ", " + std::to_string(b.min_y) + ") - (" +
         std::to_string(b.max_x) + ", " + std::to_string(b.max_y) + ")";
}

Imath::Box2i to_imath(const Box2i& b) {
  return Imath::Box2i(Imath::V2i(b.min_x, b.min_y), Imath::V2i(b.max_x, b.max_y));
}

Box2i from_imath(const Imath::Box2i& b) {
  return Box2i{b.min.x, b.min.y, b.max.x, b.max.y};
}

Imf::PixelType pixel_type(Precision p) {
  return p == Precision::f16 ? Imf::HALF : Imf::FLOAT;
}

std::vector<std::string> channel_names_for_write(const std::string& layer, int channels) {
  std::vector<std::string> names;
  if (layer.empty()) {
    if (channels == 1) return {"Y"};
    for (int c = 0; c < channels; ++c) names.emplace_back(k_rgba[c]);
  } else {
    for (int c = 0; c < channels; ++c) names.push_back(layer + "." + k_xyzw[c]);
  }
  return names;
}

void check_layer_name(const std::string& path, const std::string& name) {
  const bool bad_char = std::any_of(name.begin(), name.end(), [](char ch) {
    return std::isspace(static_cast<unsigned char>(ch)) ||
           std::iscntrl(static_cast<unsigned char>(ch));
  });
  if (!name.empty() && (bad_char || name.front() == '.' || name.back() == '.' ||
                        name.find("..") != std::string::npos)) {
    throw InputError("map::write_exr(): layer name " + quoted(name) + " for '" + path +
                     "' is not valid: expected no spaces or control characters and dots only "
                     "between words (e.g. 's1' or 'detail.s1')");
  }
}

// The channels that make up a layer in `list`, in map channel order; empty when absent.
std::vector<std::string> find_layer_channels(const Imf::ChannelList& list,
                                             const std::string& layer) {
  using Suffixes = std::vector<const char*>;
  // X Y Z before Y alone, so that an XYZ file is not read as luminance.
  static const std::vector<Suffixes> k_main = {
      {"R", "G", "B", "A"}, {"X", "Y", "Z", "W"}, {"Y", "A"}, {"x", "y", "z", "w"}};
  static const std::vector<Suffixes> k_named = {
      {"x", "y", "z", "w"}, {"R", "G", "B", "A"}, {"X", "Y", "Z", "W"}, {"Y", "A"}};
  const std::string prefix = layer.empty() ? std::string() : layer + ".";
  for (const Suffixes& suffixes : layer.empty() ? k_main : k_named) {
    std::vector<std::string> names;
    for (const char* s : suffixes) {
      std::string n = prefix + s;
      if (list.findChannel(n) == nullptr) break;
      names.push_back(std::move(n));
    }
    if (!names.empty()) return names;
  }
  if (layer.empty()) {
    auto it = list.begin();
    if (it != list.end()) {
      auto second = it;
      ++second;
      if (second == list.end()) return {it.name()};
    }
  }
  return {};
}

std::vector<std::string> layers_of(const Imf::ChannelList& list) {
  std::vector<std::string> layers;
  for (auto it = list.begin(); it != list.end(); ++it) {
    const std::string name = it.name();
    const std::size_t dot = name.rfind('.');
    std::string layer = dot == std::string::npos ? std::string() : name.substr(0, dot);
    if (std::find(layers.begin(), layers.end(), layer) == layers.end()) {
      layers.push_back(std::move(layer));
    }
  }
  return layers;
}

std::string join_channels(const Imf::ChannelList& list) {
  std::string text;
  int n = 0;
  for (auto it = list.begin(); it != list.end(); ++it, ++n) {
    if (n == 24) return text + ", ...";
    text += (text.empty() ? "" : ", ") + std::string(it.name());
  }
  return text.empty() ? std::string("none") : text;
}

// Refuses a missing, empty or non-EXR file before OpenEXR gives a vaguer message.
void check_exr_file(const char* fn, const std::string& path) {
  detail::require_input_file(fn, path);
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

int select_part(const char* fn, const std::string& path, const Imf::MultiPartInputFile& file,
                const std::string& part_name) {
  if (file.parts() < 1) {
    throw InputError(std::string(fn) + ": '" + path + "' holds no parts");
  }
  if (part_name.empty()) return 0;
  std::string names;
  for (int p = 0; p < file.parts(); ++p) {
    const Imf::Header& h = file.header(p);
    if (h.hasName()) {
      if (h.name() == part_name) return p;
      names += (names.empty() ? "" : ", ") + quoted(h.name());
    }
  }
  throw InputError(std::string(fn) + ": '" + path + "' has no part named " + quoted(part_name) +
                   "; its parts are: " + (names.empty() ? std::string("one unnamed part") : names));
}

std::vector<NamedLayer> read_layers(const char* fn, const std::string& path,
                                    const std::vector<std::string>& layer_names,
                                    Precision precision, ExrLayout* layout,
                                    const std::string& part_name) {
  check_exr_file(fn, path);
  try {
    Imf::MultiPartInputFile file(path.c_str());
    const int part = select_part(fn, path, file, part_name);
    const Imf::Header& header = file.header(part);
    if (header.hasType() && Imf::isDeepData(header.type())) {
      throw InputError(std::string(fn) + ": part " + std::to_string(part) + " of '" + path +
                       "' holds deep data (" + header.type() +
                       "), which furrow does not read; expected a flat scanline or tiled image");
    }
    const Imf::ChannelList& channels = header.channels();
    const Imath::Box2i dw = header.dataWindow();
    const int width = dw.max.x - dw.min.x + 1;
    const int height = dw.max.y - dw.min.y + 1;

    std::vector<NamedLayer> layers;
    Imf::FrameBuffer fb;
    // A channel asked for twice (two names for one layer) is read once and copied.
    struct Copy {
      std::size_t from_layer, to_layer;
      int from_channel, to_channel;
    };
    std::vector<Copy> copies;
    std::map<std::string, std::pair<std::size_t, int>> first_use;
    for (const std::string& name : layer_names) {
      const std::vector<std::string> names = find_layer_channels(channels, name);
      if (names.empty()) {
        throw InputError(std::string(fn) + ": '" + path + "' has no " + layer_label(name) +
                         "; its channels are: " + join_channels(channels));
      }
      if (name.empty() && names.front() == "Y" &&
          (channels.findChannel("RY") != nullptr || channels.findChannel("BY") != nullptr)) {
        throw InputError(std::string(fn) + ": '" + path +
                         "' stores colour as luminance and subsampled chroma (Y RY BY); "
                         "expected R G B channels (convert it to RGB first)");
      }
      for (const std::string& n : names) {
        const Imf::Channel& ch = channels[n];
        if (ch.xSampling != 1 || ch.ySampling != 1) {
          throw InputError(std::string(fn) + ": channel " + quoted(n) + " of '" + path +
                           "' is subsampled (" + std::to_string(ch.xSampling) + " x " +
                           std::to_string(ch.ySampling) + "); expected full resolution");
        }
      }
      layers.push_back(NamedLayer{name, Map(width, height, int(names.size()), precision)});
    }
    for (std::size_t l = 0; l < layers.size(); ++l) {
      const std::vector<std::string> names = find_layer_channels(channels, layers[l].name);
      Map& m = layers[l].map;
      const std::size_t bpc = bytes_per_channel(precision);
      const std::size_t x_stride = bpc * std::size_t(m.channels());
      for (int c = 0; c < m.channels(); ++c) {
        const auto seen = first_use.find(names[c]);
        if (seen != first_use.end()) {
          copies.push_back(Copy{seen->second.first, l, seen->second.second, c});
          continue;
        }
        first_use.emplace(names[c], std::make_pair(l, c));
        char* base = static_cast<char*>(m.data()) + std::size_t(c) * bpc;
        fb.insert(names[c], Imf::Slice::Make(pixel_type(precision), base, dw.min, width, height,
                                             x_stride, x_stride * std::size_t(width)));
      }
    }
    Imf::InputPart in(file, part);
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (const Copy& cp : copies) {
      const Map& from = layers[cp.from_layer].map;
      Map& to = layers[cp.to_layer].map;
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          to.set(x, y, cp.to_channel, from.get(x, y, cp.from_channel));
        }
      }
    }
    if (layout != nullptr) {
      layout->data_window = from_imath(dw);
      layout->display_window = from_imath(header.displayWindow());
      layout->attributes.clear();
      for (auto it = header.begin(); it != header.end(); ++it) {
        const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
        const std::string key = it.name();
        if (s != nullptr && key != "name" && key != "type") layout->attributes[key] = s->value();
      }
    }
    return layers;
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(std::string(fn) + ": '" + path +
                     "' declares more pixels than fit in memory (corrupt file?)");
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
}

// The header of a file of width x height texels written with `options` (windows, compression,
// tiling, attributes); channels are added by the caller.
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
  if (options.threads < 0) {
    throw UsageError(std::string(fn) + ": " + std::to_string(options.threads) +
                     " codec threads for '" + path + "', expected 0 (global setting) or more");
  }

  Imf::Header header(to_imath(display_window), to_imath(data_window), 1.0f, Imath::V2f(0, 0), 1.0f,
                     Imf::INCREASING_Y, Imf::Compression(int(options.compression)));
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

}  // namespace

const char* to_string(ExrCompression c) {
  switch (c) {
    case ExrCompression::none:
      return "none";
    case ExrCompression::rle:
      return "rle";
    case ExrCompression::zips:
      return "zips";
    case ExrCompression::zip:
      return "zip";
    case ExrCompression::piz:
      return "piz";
    case ExrCompression::pxr24:
      return "pxr24";
    case ExrCompression::b44:
      return "b44";
    case ExrCompression::b44a:
      return "b44a";
    case ExrCompression::dwaa:
      return "dwaa";
    case ExrCompression::dwab:
      return "dwab";
  }
  throw InternalError("map::to_string(ExrCompression): unknown value " + std::to_string(int(c)));
}

ExrCompression parse_exr_compression(const std::string& text) {
  std::string names;
  for (ExrCompression c : k_all_compressions) {
    if (text == to_string(c)) return c;
    names += (names.empty() ? "" : ", ") + std::string(to_string(c));
  }
  throw UsageError("map::parse_exr_compression(): unknown EXR compression " + quoted(text) +
                   ", expected one of " + names);
}

bool is_lossless(ExrCompression c) {
  switch (c) {
    case ExrCompression::none:
    case ExrCompression::rle:
    case ExrCompression::zips:
    case ExrCompression::zip:
    case ExrCompression::piz:
      return true;
    default:
      // pxr24 rounds float to 24 bits; b44 and dwa quantize half.
      return false;
  }
}

void write_exr(const std::string& path, const std::vector<NamedLayer>& layers,
               const ExrWriteOptions& options) {
  const char* fn = "map::write_exr()";
  if (layers.empty()) {
    throw InputError(std::string(fn) + ": no layers to write to '" + path + "'");
  }
  const int width = layers.front().map.width();
  const int height = layers.front().map.height();
  std::set<std::string> channel_names;
  for (const NamedLayer& layer : layers) {
    check_layer_name(path, layer.name);
    if (layer.map.empty()) {
      throw InputError(std::string(fn) + ": " + layer_label(layer.name) + " for '" + path +
                       "' is an empty map");
    }
    if (layer.map.width() != width || layer.map.height() != height) {
      throw InputError(std::string(fn) + ": " + layer_label(layer.name) + " for '" + path +
                       "' is " + std::to_string(layer.map.width()) + " x " +
                       std::to_string(layer.map.height()) + ", expected " + std::to_string(width) +
                       " x " + std::to_string(height) + " as the first layer");
    }
    for (const std::string& n : channel_names_for_write(layer.name, layer.map.channels())) {
      if (!channel_names.insert(n).second) {
        throw InputError(std::string(fn) + ": channel " + quoted(n) + " for '" + path +
                         "' is written twice (layer " + quoted(layer.name) +
                         " given twice?); expected distinct layer names");
      }
    }
  }
  Imf::Header header = make_header(fn, path, width, height, options);
  // OpenEXR converts pixel types when reading only; maps are brought to the stored precision
  // here (half rounds to nearest even, as float_to_half does).
  std::vector<Map> converted;
  converted.reserve(layers.size());
  for (const NamedLayer& layer : layers) {
    if (layer.map.precision() != options.precision) {
      converted.push_back(layer.map.converted(options.precision));
    }
  }
  Imf::FrameBuffer fb;
  const Imath::V2i origin = header.dataWindow().min;
  std::size_t next_converted = 0;
  for (const NamedLayer& layer : layers) {
    const Map& m =
        layer.map.precision() == options.precision ? layer.map : converted[next_converted++];
    const std::vector<std::string> names = channel_names_for_write(layer.name, m.channels());
    const std::size_t bpc = bytes_per_channel(m.precision());
    const std::size_t x_stride = bpc * std::size_t(m.channels());
    for (int c = 0; c < m.channels(); ++c) {
      header.channels().insert(names[c], Imf::Channel(pixel_type(options.precision)));
      const char* base = static_cast<const char*>(m.data()) + std::size_t(c) * bpc;
      fb.insert(names[c], Imf::Slice::Make(pixel_type(options.precision), base, origin, width,
                                           height, x_stride, x_stride * std::size_t(width)));
    }
  }

  AtomicFile file(path);
  const int threads = options.threads > 0 ? options.threads : Imf::globalThreadCount();
  try {
    if (options.tiled) {
      Imf::TiledOutputFile out(file.temp_path().c_str(), header, threads);
      out.setFrameBuffer(fb);
      out.writeTiles(0, out.numXTiles(0) - 1, 0, out.numYTiles(0) - 1);
    } else {
      Imf::OutputFile out(file.temp_path().c_str(), header, threads);
      out.setFrameBuffer(fb);
      out.writePixels(height);
    }
    // OpenEXR writes the chunk offset table in its destructor and swallows errors there (disk
    // full), so the table is read back before the file is put in place.
    Imf::MultiPartInputFile check(file.temp_path().c_str(), 0, false);
    if (!Imf::InputPart(check, 0).isComplete()) {
      throw OutputError(std::string(fn) + ": '" + file.temp_path() + "' (the temporary for '" +
                        path + "') was left incomplete (disk full?)");
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw OutputError(std::string(fn) + ": cannot write '" + path + "' (through '" +
                      file.temp_path() + "'): " + e.what());
  }
  file.commit();
}

std::vector<NamedLayer> read_exr_layers(const std::string& path,
                                        const std::vector<std::string>& layer_names,
                                        Precision precision, ExrLayout* layout,
                                        const std::string& part_name) {
  return read_layers("map::read_exr_layers()", path, layer_names, precision, layout, part_name);
}

Map read_exr(const std::string& path, const std::string& layer_name, Precision precision,
             ExrLayout* layout) {
  return std::move(
      read_layers("map::read_exr()", path, {layer_name}, precision, layout, "").front().map);
}

std::vector<std::string> list_exr_layers(const std::string& path) {
  const char* fn = "map::list_exr_layers()";
  check_exr_file(fn, path);
  try {
    Imf::MultiPartInputFile file(path.c_str());
    if (file.parts() < 1) throw InputError(std::string(fn) + ": '" + path + "' holds no parts");
    return layers_of(file.header(0).channels());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
}

struct ExrRowReader::Impl {
  std::string path;
  std::unique_ptr<Imf::MultiPartInputFile> file;
  Imath::Box2i dw;
  std::vector<std::string> names;
  std::mutex mutex;
};

ExrRowReader::ExrRowReader(const std::string& path) : m(std::make_unique<Impl>()) {
  const char* fn = "map::ExrRowReader()";
  m->path = path;
  check_exr_file(fn, path);
  try {
    m->file = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
    const Imf::Header& header = m->file->header(0);
    if (header.hasType() && Imf::isDeepData(header.type()))
      throw InputError(std::string(fn) + ": '" + path + "' holds deep data (" + header.type() +
                       "); expected a flat scanline or tiled image");
    m->dw = header.dataWindow();
    m->names = find_layer_channels(header.channels(), "");
    if (m->names.empty())
      throw InputError(std::string(fn) + ": '" + path + "' has no main layer; its channels are: " +
                       join_channels(header.channels()));
    for (const auto& n : m->names)
      if (header.channels()[n].xSampling != 1 || header.channels()[n].ySampling != 1)
        throw InputError(std::string(fn) + ": channel " + quoted(n) + " of '" + path +
                         "' is subsampled; expected full resolution");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
}

ExrRowReader::~ExrRowReader() = default;
int ExrRowReader::width() const {
  return m->dw.max.x - m->dw.min.x + 1;
}
int ExrRowReader::height() const {
  return m->dw.max.y - m->dw.min.y + 1;
}
int ExrRowReader::channels() const {
  return int(m->names.size());
}

Map ExrRowReader::read_rows(int y0, int y1) {
  const char* fn = "map::ExrRowReader::read_rows()";
  if (y0 < 0 || y1 > height() || y0 >= y1)
    throw InternalError(std::string(fn) + ": rows " + std::to_string(y0) + ".." +
                        std::to_string(y1) + " outside '" + m->path + "'");
  Map out(width(), y1 - y0, channels(), Precision::f32);
  const std::size_t xs = 4 * std::size_t(out.channels());
  Imf::FrameBuffer fb;
  for (int c = 0; c < out.channels(); ++c)
    fb.insert(m->names[std::size_t(c)],
              Imf::Slice::Make(Imf::FLOAT, static_cast<char*>(out.data()) + 4 * std::size_t(c),
                               Imath::V2i(m->dw.min.x, m->dw.min.y + y0), out.width(), out.height(),
                               xs, xs * std::size_t(out.width())));
  std::lock_guard<std::mutex> lock(m->mutex);
  try {
    Imf::InputPart in(*m->file, 0);
    in.setFrameBuffer(fb);
    in.readPixels(m->dw.min.y + y0, m->dw.min.y + y1 - 1);
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read rows " + std::to_string(y0) + ".." +
                     std::to_string(y1 - 1) + " of '" + m->path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
  return out;
}

struct ExrTileWriter::Impl {
  std::string path;
  int width, height;
  std::vector<std::pair<std::string, int>> layers;
  ExrWriteOptions options;
  AtomicFile file;
  Imf::Header header;
  std::unique_ptr<Imf::TiledOutputFile> out;
  std::vector<long long> covered;  // per file tile: texels that have arrived
  std::mutex mutex;
  Impl(const std::string& p, int w, int h, std::vector<std::pair<std::string, int>> l,
       const ExrWriteOptions& o)
      : path(p), width(w), height(h), layers(std::move(l)), options(o), file(p) {}
};

ExrTileWriter::ExrTileWriter(const std::string& path, int width, int height,
                             std::vector<std::pair<std::string, int>> layers,
                             const ExrWriteOptions& options) {
  const char* fn = "map::ExrTileWriter()";
  ExrWriteOptions o = options;
  o.tiled = true;
  m = std::make_unique<Impl>(path, width, height, std::move(layers), o);
  std::set<std::string> names;
  for (const auto& [name, channels] : m->layers) {
    check_layer_name(path, name);
    for (const std::string& n : channel_names_for_write(name, channels))
      if (!names.insert(n).second)
        throw InputError(std::string(fn) + ": channel " + quoted(n) + " for '" + path +
                         "' is written twice; expected distinct layer names");
  }
  m->header = make_header(fn, path, width, height, o);
  m->header.lineOrder() = Imf::RANDOM_Y;  // tiles arrive in whatever order they finish
  for (const auto& [name, channels] : m->layers)
    for (const std::string& n : channel_names_for_write(name, channels))
      m->header.channels().insert(n, Imf::Channel(pixel_type(o.precision)));
  const int threads = o.threads > 0 ? o.threads : Imf::globalThreadCount();
  try {
    m->out =
        std::make_unique<Imf::TiledOutputFile>(m->file.temp_path().c_str(), m->header, threads);
  } catch (const std::exception& e) {
    throw OutputError(std::string(fn) + ": cannot create '" + path + "': " + e.what());
  }
  m->covered.assign(std::size_t(m->out->numXTiles(0)) * std::size_t(m->out->numYTiles(0)), 0);
}

ExrTileWriter::~ExrTileWriter() = default;

void ExrTileWriter::write(const Rect& r, const std::vector<const Map*>& maps) {
  write_from(r, maps, Rect{0, 0, m->width, m->height});
}

void ExrTileWriter::write_local(const Rect& r, const std::vector<const Map*>& maps) {
  write_from(r, maps, r);
}

// `maps` hold the texels of rect `held` (the whole file, or just r).
void ExrTileWriter::write_from(const Rect& r, const std::vector<const Map*>& maps,
                               const Rect& held) {
  const char* fn = "map::ExrTileWriter::write()";
  std::lock_guard<std::mutex> lock(m->mutex);
  if (!m->out) throw InternalError(std::string(fn) + ": '" + m->path + "' is already committed");
  if (maps.size() != m->layers.size())
    throw InternalError(std::string(fn) + ": " + std::to_string(maps.size()) + " maps for " +
                        std::to_string(m->layers.size()) + " layers of '" + m->path + "'");
  const int tw = m->options.tile_width, th = m->options.tile_height;
  if (r.x < 0 || r.y < 0 || r.width <= 0 || r.height <= 0 || r.x + r.width > m->width ||
      r.y + r.height > m->height)
    throw InternalError(std::string(fn) + ": rectangle at (" + std::to_string(r.x) + ", " +
                        std::to_string(r.y) + ") lies outside '" + m->path + "'");
  Imf::FrameBuffer fb;
  for (std::size_t l = 0; l < maps.size(); ++l) {
    const Map& map = *maps[l];
    if (map.width() != held.width || map.height() != held.height ||
        map.channels() != m->layers[l].second || map.precision() != m->options.precision)
      throw InternalError(std::string(fn) + ": " + layer_label(m->layers[l].first) + " of '" +
                          m->path + "' does not match the declared size, channels or precision");
    const auto names = channel_names_for_write(m->layers[l].first, map.channels());
    const std::size_t bpc = bytes_per_channel(map.precision());
    const std::size_t xs = bpc * std::size_t(map.channels());
    for (int c = 0; c < map.channels(); ++c)
      fb.insert(names[std::size_t(c)],
                Imf::Slice::Make(pixel_type(map.precision()),
                                 static_cast<const char*>(map.data()) + std::size_t(c) * bpc,
                                 Imath::V2i(held.x, held.y), held.width, held.height, xs,
                                 xs * std::size_t(held.width)));
  }
  // A file tile is encoded once every texel of it has arrived (rectangles need not follow the
  // file's tiles: compute tiles may be bands). Maps that hold only r must complete every file
  // tile they touch, since their texels are gone after this call.
  const int nx = m->out->numXTiles(0);
  std::vector<std::pair<int, int>> ready;
  for (int ty = r.y / th; ty <= (r.y + r.height - 1) / th; ++ty)
    for (int tx = r.x / tw; tx <= (r.x + r.width - 1) / tw; ++tx) {
      const int x0 = std::max(r.x, tx * tw), x1 = std::min(r.x + r.width, (tx + 1) * tw);
      const int y0 = std::max(r.y, ty * th), y1 = std::min(r.y + r.height, (ty + 1) * th);
      auto& got = m->covered[std::size_t(ty) * std::size_t(nx) + std::size_t(tx)];
      got += (long long)(x1 - x0) * (y1 - y0);
      const long long full = (long long)(std::min(m->width, (tx + 1) * tw) - tx * tw) *
                             (std::min(m->height, (ty + 1) * th) - ty * th);
      if (got == full)
        ready.emplace_back(tx, ty);
      else if (held.width != m->width || held.height != m->height)
        throw InternalError(std::string(fn) + ": a band of '" + m->path +
                            "' does not cover whole file tiles of " + std::to_string(tw) + "x" +
                            std::to_string(th));
    }
  try {
    m->out->setFrameBuffer(fb);
    // Runs of ready tiles in a row go in one call, which OpenEXR encodes on its codec threads.
    for (std::size_t i = 0; i < ready.size();) {
      std::size_t j = i + 1;
      while (j < ready.size() && ready[j].second == ready[i].second &&
             ready[j].first == ready[j - 1].first + 1)
        ++j;
      m->out->writeTiles(ready[i].first, ready[j - 1].first, ready[i].second, ready[i].second);
      i = j;
    }
  } catch (const std::exception& e) {
    throw OutputError(std::string(fn) + ": cannot write tiles of '" + m->path + "': " + e.what());
  }
}

void ExrTileWriter::commit() {
  const char* fn = "map::ExrTileWriter::commit()";
  std::lock_guard<std::mutex> lock(m->mutex);
  const int nx = m->out->numXTiles(0), tw = m->options.tile_width, th = m->options.tile_height;
  long long missing = 0;
  for (std::size_t i = 0; i < m->covered.size(); ++i) {
    const int tx = int(i) % nx, ty = int(i) / nx;
    missing += m->covered[i] != (long long)(std::min(m->width, (tx + 1) * tw) - tx * tw) *
                                    (std::min(m->height, (ty + 1) * th) - ty * th);
  }
  if (missing)
    throw InternalError(std::string(fn) + ": " + std::to_string(missing) + " tiles of '" + m->path +
                        "' were never written");
  try {
    m->out.reset();  // writes the chunk table
    Imf::MultiPartInputFile check(m->file.temp_path().c_str(), 0, false);
    if (!Imf::InputPart(check, 0).isComplete())
      throw OutputError(std::string(fn) + ": '" + m->file.temp_path() + "' (the temporary for '" +
                        m->path + "') was left incomplete (disk full?)");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw OutputError(std::string(fn) + ": cannot finish '" + m->path + "': " + e.what());
  }
  m->file.commit();
}

void set_exr_threads(int threads) {
  if (threads < 0) {
    throw UsageError("map::set_exr_threads(): " + std::to_string(threads) +
                     " threads, expected 0 (decode on the calling thread) or more");
  }
  Imf::setGlobalThreadCount(threads);
}

}  // namespace furrow::map
