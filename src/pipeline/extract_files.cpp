#include "furrow/pipeline/extract_files.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <mutex>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/exr_row_reader.hpp"
#include "furrow/map/exr_tile_writer.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/tile_grid.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/support.hpp"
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

map::Map crop_rows(const map::Map& m, int y0, int rows) {
  map::Map out(m.width(), rows, m.channels(), m.precision());
  const std::size_t row =
      std::size_t(m.width()) * std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
  std::copy_n(static_cast<const unsigned char*>(m.data()) + std::size_t(y0) * row,
              std::size_t(rows) * row, static_cast<unsigned char*>(out.data()));
  return out;
}

void require_size(const RowSource& a, const RowSource& b) {
  if (a.width() != b.width() || a.height() != b.height())
    throw InputError("pipeline::extract_files(): " + b.path() + " is " + std::to_string(b.width()) +
                     "x" + std::to_string(b.height()) + " but " + a.path() + " is " +
                     std::to_string(a.width()) + "x" + std::to_string(a.height()) +
                     "; expected the same size");
}

// Before any band is read: a file that is no normal map is named, not found inside a band.
void require_normals(const RowSource& m) {
  if (m.channels() < 3)
    throw InputError("pipeline::extract_files(): " + m.path() + " has " +
                     std::to_string(m.channels()) +
                     " channel(s); expected a normal map (3 or 4 channels: x y z)");
}

}  // namespace

ExtractFilesReport extract_files(const ops::Target& target, const ExtractFiles& job,
                                 const ExtractOptions& options) {
  if (job.expressions.empty())
    throw UsageError("pipeline::extract_files(): no expression to extract");
  if (!std::filesystem::is_directory(job.out_dir))
    throw UsageError("pipeline::extract_files(): output folder " + job.out_dir + " does not exist");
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
  }

  ExtractFilesReport report;
  report.width = neutral.width();
  report.height = neutral.height();
  ExtractOptions opt = options;
  // Sigmas from the whole map's size, not a band's.
  opt.sigmas = report.sigmas = resolve_sigmas(options, report.width, report.height);
  report.halo = ops::blur_radius(opt.sigmas.back());
  const long long texels = (long long)opt.schedule.tile_size * opt.schedule.tile_size;
  int rows = job.band_rows > 0 ? job.band_rows : int(texels / std::max(1, report.width));
  rows = std::max(64, (rows + 63) / 64 * 64);  // whole 64-row file tiles per band
  report.band_rows = rows;
  report.bands = (report.height + rows - 1) / rows;
  if (job.progress) job.progress(0, report.bands);  // the loop starts (its clock, a bar)

  // The output files, encoded tile by tile as the bands finish.
  std::vector<std::unique_ptr<map::ExrTileWriter>> writers;
  const auto layers = detail_layers(opt.sigmas.size());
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

  // Per band: read (decode the rows with their halo), extract (the device work, through
  // `target`), write (encode the kept rows); a band reads only once the band bands_in_flight
  // before it is written, which bounds host memory.
  struct Band {
    map::Map support, neutral;
    std::vector<map::Map> expressions;
    std::vector<std::vector<map::Map>> kept;  // per expression: details then frames, core rows
    long long bad_neutral = 0;
    std::vector<long long> bad;
  };
  std::vector<Band> bands(std::size_t(report.bands));
  std::mutex mutex;  // guards `done`
  int done = 0;
  auto rows_of = [&](int b) {
    const int y0 = b * rows, y1 = std::min(report.height, y0 + rows);
    return std::array<int, 4>{y0, y1, std::max(0, y0 - report.halo),
                              std::min(report.height, y1 + report.halo)};
  };
  graph::TaskGraph g;
  std::vector<graph::Task> writes;
  const int in_flight = std::max(1, job.bands_in_flight);
  for (int b = 0; b < report.bands; ++b) {
    const std::string name = " band " + std::to_string(b);
    auto read = g.host("read" + name, [&, b] {
      const auto [y0, y1, h0, h1] = rows_of(b);
      Band& band = bands[std::size_t(b)];
      if (mask) band.support = mask->rows(h0, h1);
      const map::Map* sp = mask ? &band.support : nullptr;
      band.neutral = neutral.rows(h0, h1);
      band.bad_neutral = ops::count_bad_normals(band.neutral, sp, y0 - h0, y1 - h0);
      for (auto& e : expressions) {
        band.expressions.push_back(e->rows(h0, h1));
        band.bad.push_back(ops::count_bad_normals(band.expressions.back(), sp, y0 - h0, y1 - h0));
      }
    });
    auto extract = g.host("extract" + name, [&, b] {
      const auto [y0, y1, h0, h1] = rows_of(b);
      Band& band = bands[std::size_t(b)];
      const map::Map* sp = mask ? &band.support : nullptr;
      const ScaleStack n0 = build_scales(target, band.neutral, sp, opt);
      for (const auto& e : band.expressions) {
        const DetailMaps d = extract_expression(target, n0, build_scales(target, e, sp, opt), opt);
        DetailMaps core;  // the band's own rows, without the halo
        for (const auto& q : d.details) core.details.push_back(crop_rows(q, y0 - h0, y1 - y0));
        for (const auto& f : d.frames) core.frames.push_back(crop_rows(f, y0 - h0, y1 - y0));
        // In the file's precision here, on the band's own thread, not in the ordered writes.
        const graph::HostSpan span(target.executor(), "to the file's logs" + name,
                                   graph::HostSpan::Kind::work);
        auto file_maps = detail_file_maps(std::move(core));
        for (auto& m : file_maps)
          if (m.precision() != opt.file_precision) m = m.converted(opt.file_precision);
        band.kept.push_back(std::move(file_maps));
      }
      band.neutral = map::Map();
      band.expressions.clear();
    });
    auto write = g.host("write" + name, [&, b] {
      const auto [y0, y1, h0, h1] = rows_of(b);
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
    read.precede(extract);
    extract.precede(write);
    if (b >= in_flight) writes[std::size_t(b - in_flight)].precede(read);
    // Bands are encoded in order, so that the file's chunks are laid out the same way on
    // every run: a rerun writes the same bytes.
    if (b > 0) writes.back().precede(write);
    writes.push_back(write);
  }
  // Host tasks on the target's own executor: the trace shows decoding and encoding beside the
  // device work of the bands' ops, which run (re-entrantly) on the same executor and budget.
  target.run(g);
  for (auto& w : writers) w->commit();

  std::vector<long long> bad(expressions.size() + 1, 0);
  for (const auto& band : bands) {
    bad[0] += band.bad_neutral;
    for (std::size_t i = 0; i < band.bad.size(); ++i) bad[i + 1] += band.bad[i];
  }
  if (bad[0]) report.bad_normals[job.neutral] = bad[0];
  for (std::size_t i = 0; i < expressions.size(); ++i)
    if (bad[i + 1]) report.bad_normals[job.expressions[i].second] = bad[i + 1];
  return report;
}

}  // namespace furrow::pipeline
