#include "furrow/map/exr_tile_writer.hpp"

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <algorithm>
#include <mutex>
#include <set>

#include "exr_channels.hpp"
#include "exr_header.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"

namespace furrow::map {

using namespace detail;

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
  // OpenEXR's tiled files take only slices of the stored type: other maps are converted here.
  std::vector<Map> converted(maps.size());
  for (std::size_t l = 0; l < maps.size(); ++l) {
    if (maps[l]->precision() != m->options.precision)
      converted[l] = maps[l]->converted(m->options.precision);
    const Map& map = converted[l].empty() ? *maps[l] : converted[l];
    if (map.width() != held.width || map.height() != held.height ||
        map.channels() != m->layers[l].second)
      throw InternalError(std::string(fn) + ": " + layer_label(m->layers[l].first) + " of '" +
                          m->path + "' does not match the declared size or channels");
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

}  // namespace furrow::map
