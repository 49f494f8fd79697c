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

}  // namespace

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

void set_exr_threads(int threads) {
  if (threads < 0) {
    throw UsageError("map::set_exr_threads(): " + std::to_string(threads) +
                     " threads, expected 0 (decode on the calling thread) or more");
  }
  Imf::setGlobalThreadCount(threads);
}

}  // namespace furrow::map
