#include "furrow/pipeline/extract_files.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>

#include "furrow/error.hpp"
#include "furrow/map/content_check.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/exr_row_reader.hpp"
#include "furrow/map/exr_tile_writer.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/map/tile_grid.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/ops/tile_chain.hpp"
#include "furrow/pipeline/baked_maps_files.hpp"
#include "furrow/pipeline/detail_file.hpp"

namespace furrow::pipeline {
namespace {

// Rows of an input file: EXR is decoded band by band; PNG and JPEG, which cannot be read by
// rows cheaply here, are decoded whole once.
class RowSource {
 public:
  RowSource(const std::string& path, map::Encoding encoding) : m_path(path) {
    if (map::detect_format(path) == map::FileFormat::exr) {
      m_exr = std::make_unique<map::ExrRowReader>(path);
      m_width = m_exr->width();
      m_height = m_exr->height();
    } else {
      m_whole = map::read_image(path, encoding);
      m_width = m_whole.width();
      m_height = m_whole.height();
    }
  }
  int width() const { return m_width; }
  int height() const { return m_height; }
  int channels() const { return m_exr ? m_exr->channels() : m_whole.channels(); }
  const std::string& path() const { return m_path; }
  map::Map rows(int y0, int y1) {
    if (m_exr) return m_exr->read_rows(y0, y1);
    map::Map out(m_width, y1 - y0, m_whole.channels());
    const std::size_t row = std::size_t(m_width) * std::size_t(m_whole.channels());
    std::copy(m_whole.f32() + std::size_t(y0) * row, m_whole.f32() + std::size_t(y1) * row,
              out.f32());
    return out;
  }

 private:
  std::string m_path;
  std::unique_ptr<map::ExrRowReader> m_exr;
  map::Map m_whole;
  int m_width = 0, m_height = 0;
};

void require_size(const RowSource& a, const RowSource& b) {
  if (a.width() != b.width() || a.height() != b.height())
    throw InputError("pipeline::extract_files(): " + b.path() + " is " + std::to_string(b.width()) +
                     "x" + std::to_string(b.height()) + " but " + a.path() + " is " +
                     std::to_string(a.width()) + "x" + std::to_string(a.height()) +
                     "; expected the same size");
}

// Before any band is read: a file that is no normal map is named, not found inside a band.
// Its normals are checked for unit length on up to 64 rows spread over it (map/content_check.hpp):
// a picture or a colour-encoded normal map would give wrong details without a word.
void require_normals(RowSource& m) {
  if (m.channels() < 3)
    throw InputError("pipeline::extract_files(): " + m.path() + " has " +
                     std::to_string(m.channels()) +
                     " channel(s); expected a normal map (3 or 4 channels: x y z)");
  map::NormalCheck check;
  const int step = std::max(1, m.height() / 64);
  for (int y = step / 2; y < m.height(); y += step) check.add(m.rows(y, y + 1), y);
  try {
    check.require(m.path());
  } catch (const InputError& e) {
    throw InputError(std::string("pipeline::extract_files(): ") + e.what());
  }
}

}  // namespace

ExtractFilesReport extract_files(const ops::Target& target, const ExtractFiles& job,
                                 const ExtractOptions& options) {
  if (job.expressions.empty())
    throw UsageError("pipeline::extract_files(): no expression to extract");
  {
    // Made where missing, as bake and transfer make theirs; a file there is no folder (exit 5).
    map::make_output_folder(job.out_dir, "pipeline::extract_files()");
  }
  // The neutral's map and every expression's in one layout: an --own-uvs bake mixed with atlas
  // ones would give details of nothing (docs/cli.md).
  {
    std::vector<std::string> maps{job.neutral};
    for (const auto& e : job.expressions) maps.push_back(e.second);
    require_one_space(maps);
  }
  RowSource neutral(job.neutral, map::Encoding::normal);
  require_normals(neutral);
  std::vector<std::unique_ptr<RowSource>> expressions;
  for (const auto& e : job.expressions) {
    expressions.push_back(std::make_unique<RowSource>(e.second, map::Encoding::normal));
    require_size(neutral, *expressions.back());
    require_normals(*expressions.back());
  }
  std::unique_ptr<RowSource> mask;
  if (!job.mask.empty()) {
    mask = std::make_unique<RowSource>(job.mask, map::Encoding::value);
    require_size(neutral, *mask);
    // A mask is one channel (furrow bake's support.exr, a grey PNG): of a normal map or a
    // colour picture only the first channel would be read, a mask that means nothing.
    if (mask->channels() != 1)
      throw InputError("pipeline::extract_files(): the mask " + mask->path() + " has " +
                       std::to_string(mask->channels()) +
                       " channels; expected 1 (a support map: > 0.5 on the surface)");
  }

  ExtractFilesReport report;
  report.width = neutral.width();
  report.height = neutral.height();
  ExtractOptions opt = options;
  // Sigmas from the whole map's size, not a band's.
  opt.sigmas = report.sigmas = resolve_sigmas(options, report.width, report.height);
  const std::size_t scales = opt.sigmas.size(), K = expressions.size();
  report.halo = 0;
  for (float sigma : opt.sigmas)
    report.halo = std::max(report.halo, ops::blur_halo(sigma, opt.numerics));
  const int W = report.width;

  // Per band: read (decode the rows with their halo, as supported normals in the storage
  // precision), the band's chain on the device (every scale's blur, build and cancel, the maps
  // staying on the device between ops), then the details as the file's logs, then write
  // (encode the kept rows). A band reads only once the band bands_in_flight before it is
  // written, which bounds host memory; the chains run under the memory budget.
  struct Band {
    map::Map support, neutral;
    std::vector<map::Map> expressions;
    // Per expression and scale, the core rows: the cancelled details and the frames N_s,
    // which the chain writes (in place on zero-copy devices).
    std::vector<std::vector<map::Map>> details, frames;
    std::vector<std::vector<map::Map>> kept;  // per expression: the file's layers
    ops::BadNormals bad_neutral;
    std::vector<ops::BadNormals> bad;
  };
  auto rows_of = [&](int rows, int b) {
    const int y0 = b * rows, y1 = std::min(report.height, y0 + rows);
    return std::array<int, 4>{y0, y1, std::max(0, y0 - report.halo),
                              std::min(report.height, y1 + report.halo)};
  };
  // The band's chain; returns its downloads and the uploads, which its read precedes.
  struct Chain {
    std::size_t device_bytes = 0;
    std::vector<graph::Task> uploads, downloads;
  };
  auto add_chain = [&](graph::TaskGraph& g, int rows, int b, Band& band) {
    const auto [y0, y1, h0, h1] = rows_of(rows, b);
    ops::TileChain chain(target, g, "band " + std::to_string(b), opt.numerics, opt.schedule);
    const map::Rect whole{0, 0, W, h1 - h0}, core{0, y0 - h0, W, y1 - y0}, out{0, 0, W, y1 - y0};
    Chain result;
    auto upload = [&](const map::Map& m) {
      const ops::DeviceTile t = chain.upload(m, whole, 4, W);
      result.uploads.push_back(chain.writer(t));
      const ops::DeviceTile c = chain.tile(core, 4);
      chain.copy(t, core, c);
      return std::make_pair(t, c);
    };
    const auto [n0, n0_core] = upload(band.neutral);
    std::vector<ops::DeviceTile> e0, prev_e;
    for (std::size_t i = 0; i < K; ++i) {
      const auto [t, c] = upload(band.expressions[i]);
      e0.push_back(t);
      prev_e.push_back(c);
    }
    ops::DeviceTile prev_n = n0_core;
    for (std::size_t s = 0; s < scales; ++s) {
      const float sigma = opt.sigmas[s];
      const ops::DeviceTile n_s = chain.tile(core, 4), q0 = chain.tile(core, 4);
      ops::blur(chain, n0, n_s, sigma, true);
      ops::build_detail(chain, n_s, prev_n, q0, opt.confidence_threshold);
      chain.release(prev_n);
      for (std::size_t i = 0; i < K; ++i) {
        const ops::DeviceTile e_s = chain.host_tile(band.frames[i][s], out, 4, W, core);
        ops::blur(chain, e0[i], e_s, sigma, true);
        const ops::DeviceTile qi = chain.tile(core, 4);
        ops::build_detail(chain, e_s, prev_e[i], qi, opt.confidence_threshold);
        chain.release(prev_e[i]);
        const ops::DeviceTile d = chain.host_tile(band.details[i][s], out, 4, W, core);
        ops::cancel(chain, qi, q0, opt.form, &n_s, &e_s, d);
        chain.release(qi);
        result.downloads.push_back(chain.download(d, band.details[i][s], out));
        result.downloads.push_back(chain.download(e_s, band.frames[i][s], out));
        prev_e[i] = e_s;
      }
      chain.release(q0);
      prev_n = n_s;
    }
    result.device_bytes = chain.device_bytes();
    return result;
  };

  // Band rows: the job's, or about tile_size^2 texels, in whole 64-row file tiles, fewer while
  // a band's chain would not fit the memory budget.
  const long long texels = (long long)opt.schedule.tile_size * opt.schedule.tile_size;
  int rows = job.band_rows > 0 ? job.band_rows : int(texels / std::max(1, W));
  rows = std::max(64, (rows + 63) / 64 * 64);
  auto chain_bytes = [&](int r, int b) {  // a dry build of band b's chain
    graph::TaskGraph scratch;
    Band band;
    band.expressions.resize(K);
    band.details.assign(K, std::vector<map::Map>(scales));
    band.frames.assign(K, std::vector<map::Map>(scales));
    return add_chain(scratch, r, b, band).device_bytes;
  };
  rows = ops::band_rows_within_budget(
      target, report.height, rows, job.band_rows > 0 ? rows : 64, chain_bytes,
      "pipeline::extract_files() (" + std::to_string(W) + " texels wide)");
  report.band_rows = rows;
  report.bands = (report.height + rows - 1) / rows;
  if (job.progress) job.progress(0, report.bands);  // the loop starts (its clock, a bar)

  // The output files, encoded tile by tile as the bands finish.
  std::vector<std::unique_ptr<map::ExrTileWriter>> writers;
  const auto layers = detail_layers(scales);
  for (const auto& [name, file] : job.expressions) {
    auto attributes = job.attributes;
    attributes["furrow.expression"] = name;
    attributes["furrow.neutral"] = job.neutral;
    attributes["furrow.source"] = file;
    map::ExrWriteOptions w = detail_write_options(opt.sigmas, opt, attributes);
    w.tile_width = w.tile_height = 64;
    const std::string path =
        (std::filesystem::path(job.out_dir) / ("detail_" + name + ".exr")).string();
    writers.push_back(
        std::make_unique<map::ExrTileWriter>(path, report.width, report.height, layers, w));
    report.outputs.push_back(path);
  }

  // Sized before the graph is built: the chains hold the addresses of the bands' maps.
  std::vector<Band> bands(std::size_t(report.bands));
  std::mutex mutex;  // guards `done`
  int done = 0;
  const map::Precision storage = opt.numerics.storage;
  graph::TaskGraph g;
  std::vector<graph::Task> writes;
  const int in_flight = std::max(1, job.bands_in_flight);
  for (int b = 0; b < report.bands; ++b) {
    const std::string name = " band " + std::to_string(b);
    Band& band = bands[std::size_t(b)];
    band.expressions.resize(K);
    band.details.assign(K, std::vector<map::Map>(scales));
    band.frames.assign(K, std::vector<map::Map>(scales));
    auto read = g.host("read" + name, [&, b] {
      const auto [y0, y1, h0, h1] = rows_of(rows, b);
      Band& band = bands[std::size_t(b)];
      if (mask) band.support = mask->rows(h0, h1);
      const map::Map* sp = mask ? &band.support : nullptr;
      auto prepare = [&](const map::Map& normals) {
        return ops::supported_normals(normals, sp).map.converted(storage);
      };
      {
        const map::Map rows_read = neutral.rows(h0, h1);
        band.bad_neutral = ops::count_bad_normals(rows_read, sp, y0 - h0, y1 - h0);
        band.neutral = prepare(rows_read);
      }
      for (std::size_t i = 0; i < K; ++i) {
        const map::Map rows_read = expressions[i]->rows(h0, h1);
        band.bad.push_back(ops::count_bad_normals(rows_read, sp, y0 - h0, y1 - h0));
        band.expressions[i] = prepare(rows_read);
        for (std::size_t s = 0; s < scales; ++s) {
          band.details[i][s] = map::Map(W, y1 - y0, 4, storage);
          band.frames[i][s] = map::Map(W, y1 - y0, 4, storage);
        }
      }
    });
    const Chain chain = add_chain(g, rows, b, band);
    for (const auto& u : chain.uploads) read.precede(u);
    // The device is done with the band's inputs once the chain's downloads are: what is left
    // becomes the file's layers on this band's own thread, not in the ordered writes.
    auto logs = g.host("to the file's logs" + name, [&, b] {
      Band& band = bands[std::size_t(b)];
      band.neutral = map::Map();
      band.support = map::Map();
      for (auto& e : band.expressions) e = map::Map();
      for (std::size_t i = 0; i < K; ++i) {
        DetailMaps core;
        core.details = std::move(band.details[i]);
        core.frames = std::move(band.frames[i]);
        auto file_maps = detail_file_maps(std::move(core));
        for (auto& m : file_maps)
          if (m.precision() != opt.file_precision) m = m.converted(opt.file_precision);
        band.kept.push_back(std::move(file_maps));
      }
    });
    for (auto d : chain.downloads) d.precede(logs);
    auto write = g.host("write" + name, [&, b] {
      const auto [y0, y1, h0, h1] = rows_of(rows, b);
      (void)h0;
      (void)h1;
      Band& band = bands[std::size_t(b)];
      for (std::size_t i = 0; i < writers.size(); ++i) {
        std::vector<const map::Map*> maps;
        for (const auto& k : band.kept[i]) maps.push_back(&k);
        writers[i]->write_local(map::Rect{0, y0, report.width, y1 - y0}, maps);
      }
      band.kept.clear();
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (job.progress) job.progress(done, report.bands);
    });
    logs.precede(write);
    if (b >= in_flight) writes[std::size_t(b - in_flight)].precede(read);
    // Bands are encoded in order, so that the file's chunks are laid out the same way on
    // every run: a rerun writes the same bytes.
    if (b > 0) writes.back().precede(write);
    writes.push_back(write);
  }
  // One graph for the whole extraction on the target's executor: the trace shows decoding,
  // each band's device chain and encoding side by side.
  target.run(g);
  for (auto& w : writers) w->commit();

  std::vector<ops::BadNormals> bad(expressions.size() + 1);
  for (const auto& band : bands) {
    bad[0] += band.bad_neutral;
    for (std::size_t i = 0; i < band.bad.size(); ++i) bad[i + 1] += band.bad[i];
  }
  if (bad[0].total()) report.bad_normals[job.neutral] = bad[0];
  for (std::size_t i = 0; i < expressions.size(); ++i)
    if (bad[i + 1].total()) report.bad_normals[job.expressions[i].second] = bad[i + 1];
  return report;
}

}  // namespace furrow::pipeline
