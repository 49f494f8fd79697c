#include "furrow/map/exr_io.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <set>

#include "exr_channels.hpp"
#include "exr_header.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"

namespace furrow::map {

using namespace detail;

namespace {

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
    bool all_half = true;  // every channel read is stored as half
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
        all_half = all_half && ch.type == Imf::HALF;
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
      layout->all_half = all_half;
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

// Rows converted to the stored precision at a time: enough for OpenEXR's threads to compress
// several chunks at once (zip: 16 rows each), small beside the map (8 MB a 4-channel layer at 4096
// wide).
constexpr int k_band_rows = 256;

// Rows y0 .. y0 + rows of map m brought to the band's precision (as Map::converted rounds) into
// the band's first rows. The band is a map, so counted in MapMemory as every map is.
void convert_rows(const Map& m, int y0, int rows, Map& band) {
  const std::size_t first = std::size_t(y0) * std::size_t(m.width()) * std::size_t(m.channels());
  const std::size_t n = std::size_t(rows) * std::size_t(m.width()) * std::size_t(m.channels());
  if (band.precision() == Precision::f16)
    floats_to_halves(m.f32() + first, n, band.f16());
  else
    halves_to_floats(m.f16() + first, n, band.f32());
}

}  // namespace

void write_exr(const std::string& path, const std::vector<NamedLayer>& layers,
               const ExrWriteOptions& options) {
  std::vector<LayerView> views;
  views.reserve(layers.size());
  for (const NamedLayer& layer : layers) views.push_back({layer.name, &layer.map});
  write_exr(path, views, options);
}

void write_exr(const std::string& path, const Map& map, const ExrWriteOptions& options) {
  write_exr(path, std::vector<LayerView>{{"", &map}}, options);
}

void write_exr(const std::string& path, const std::vector<LayerView>& layers,
               const ExrWriteOptions& options) {
  const char* fn = "map::write_exr()";
  if (layers.empty()) {
    throw InputError(std::string(fn) + ": no layers to write to '" + path + "'");
  }
  const int width = layers.front().map->width();
  const int height = layers.front().map->height();
  std::set<std::string> channel_names;
  std::vector<std::vector<std::string>> names;  // per layer, its channels' names in the file
  for (const LayerView& layer : layers) {
    check_layer_name(path, layer.name);
    if (layer.map->empty()) {
      throw InputError(std::string(fn) + ": " + layer_label(layer.name) + " for '" + path +
                       "' is an empty map");
    }
    if (layer.map->width() != width || layer.map->height() != height) {
      throw InputError(std::string(fn) + ": " + layer_label(layer.name) + " for '" + path +
                       "' is " + std::to_string(layer.map->width()) + " x " +
                       std::to_string(layer.map->height()) + ", expected " + std::to_string(width) +
                       " x " + std::to_string(height) + " as the first layer");
    }
    names.push_back(channel_names_for_write(layer.name, layer.map->channels()));
    for (const std::string& n : names.back()) {
      if (!channel_names.insert(n).second) {
        throw InputError(std::string(fn) + ": channel " + quoted(n) + " for '" + path +
                         "' is written twice (layer " + quoted(layer.name) +
                         " given twice?); expected distinct layer names");
      }
    }
  }
  Imf::Header header = make_header(fn, path, width, height, options);
  const Imath::V2i origin = header.dataWindow().min;
  for (const auto& layer_names : names)
    for (const std::string& n : layer_names)
      header.channels().insert(n, Imf::Channel(pixel_type(options.precision)));
  // OpenEXR converts pixel types when reading only; maps are brought to the stored precision
  // here (half rounds to nearest even, as float_to_half does), a band of rows at a time, so a
  // map written in the other precision costs no copy of itself.
  bool converting = false;
  for (const LayerView& layer : layers) converting |= layer.map->precision() != options.precision;
  // Rows a band (whole rows of tiles in a tiled file, at least k_band_rows); all at once where
  // nothing is converted.
  const int band_rows = !converting ? height
                        : options.tiled
                            ? std::max(1, k_band_rows / options.tile_height) * options.tile_height
                            : k_band_rows;
  std::vector<Map> band(layers.size());
  // The frame buffer for rows y0 .. y0 + rows: each layer's own memory, or its converted band.
  const auto frame_buffer = [&](int y0, int rows) {
    Imf::FrameBuffer fb;
    for (std::size_t l = 0; l < layers.size(); ++l) {
      const Map& m = *layers[l].map;
      const bool own = m.precision() == options.precision;
      if (!own) {
        if (band[l].empty())
          band[l] = Map(width, std::min(band_rows, height), m.channels(), options.precision);
        convert_rows(m, y0, rows, band[l]);
      }
      const std::size_t bpc = bytes_per_channel(options.precision);
      const std::size_t x_stride = bpc * std::size_t(m.channels());
      const char* rows_base = static_cast<const char*>(own ? m.data() : band[l].data());
      // The band's first row is data-window row origin.y + y0 (its own memory: row 0).
      const Imath::V2i first(origin.x, origin.y + (own ? 0 : y0));
      for (int c = 0; c < m.channels(); ++c)
        fb.insert(
            names[l][std::size_t(c)],
            Imf::Slice::Make(pixel_type(options.precision), rows_base + std::size_t(c) * bpc, first,
                             width, own ? height : rows, x_stride, x_stride * std::size_t(width)));
    }
    return fb;
  };

  AtomicFile file(path);
  const int threads = options.threads > 0 ? options.threads : Imf::globalThreadCount();
  try {
    if (options.tiled) {
      Imf::TiledOutputFile out(file.temp_path().c_str(), header, threads);
      for (int y0 = 0; y0 < height; y0 += band_rows) {
        const int rows = std::min(band_rows, height - y0);
        out.setFrameBuffer(frame_buffer(y0, rows));
        out.writeTiles(0, out.numXTiles(0) - 1, y0 / options.tile_height,
                       (y0 + rows - 1) / options.tile_height);
      }
    } else {
      Imf::OutputFile out(file.temp_path().c_str(), header, threads);
      for (int y0 = 0; y0 < height; y0 += band_rows) {
        const int rows = std::min(band_rows, height - y0);
        out.setFrameBuffer(frame_buffer(y0, rows));
        out.writePixels(rows);
      }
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

std::map<std::string, std::string> read_exr_attributes(const std::string& path) {
  const char* fn = "map::read_exr_attributes()";
  check_exr_file(fn, path);
  try {
    Imf::MultiPartInputFile file(path.c_str());
    if (file.parts() < 1) throw InputError(std::string(fn) + ": '" + path + "' holds no parts");
    std::map<std::string, std::string> out;
    const Imf::Header& h = file.header(0);
    for (auto it = h.begin(); it != h.end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        out[it.name()] = s->value();
    return out;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
}

void set_exr_threads(int threads) {
  if (threads < 0) {
    throw UsageError("map::set_exr_threads(): " + std::to_string(threads) +
                     " threads, expected 0 (decode on the calling thread) or more");
  }
  Imf::setGlobalThreadCount(threads);
}

}  // namespace furrow::map
