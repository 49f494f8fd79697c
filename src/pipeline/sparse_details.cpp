#include "furrow/pipeline/sparse_details.hpp"

#include <cmath>

#include "furrow/error.hpp"

namespace furrow::pipeline {

DetailMaps sparse_details(DetailMaps maps, double bound_degrees, int tile) {
  if (maps.sparse()) return maps;
  if (maps.form != DetailForm::logs)
    throw InternalError(
        "pipeline::sparse_details(): the details are quaternions; give them as logs");
  if (!(bound_degrees >= 0))
    throw InternalError("pipeline::sparse_details(): bound " + std::to_string(bound_degrees) +
                        " degrees, expected 0 or more");
  // A log's length is half the detail's angle in radians.
  const double bound_log = bound_degrees * M_PI / 360.0;
  for (std::size_t s = 0; s < maps.details.size(); ++s) {
    const map::Map& logs = maps.details[s];
    if (logs.channels() != 3)
      throw InternalError("pipeline::sparse_details(): a log map of " +
                          std::to_string(logs.channels()) + " channels, expected 3");
    std::vector<char> kept;  // per tile, in SparseMap's order: the frames keep the same tiles
    maps.sparse_details.emplace_back(logs, tile, [&](const map::Map& m, map::Rect r) {
      bool keep = false;
      for (int y = r.y; y < r.y + r.height && !keep; ++y)
        for (int x = r.x; x < r.x + r.width && !keep; ++x) {
          const double a = m.get(x, y, 0), b = m.get(x, y, 1), c = m.get(x, y, 2);
          keep = !(std::sqrt(a * a + b * b + c * c) <= bound_log);
        }
      kept.push_back(keep);
      return keep;
    });
    if (s < maps.frames.size()) {
      std::size_t next = 0;
      maps.sparse_frames.emplace_back(
          maps.frames[s], tile, [&](const map::Map&, map::Rect) { return kept[next++] != 0; });
    }
  }
  maps.details.clear();
  maps.frames.clear();
  return maps;
}

DetailMaps dense_details(const DetailMaps& maps) {
  if (!maps.sparse()) return maps;
  DetailMaps out;
  out.sigmas = maps.sigmas;
  out.attributes = maps.attributes;
  out.form = maps.form;
  out.stored_half = maps.stored_half;
  for (const auto& m : maps.sparse_details) out.details.push_back(m.dense());
  for (const auto& m : maps.sparse_frames) out.frames.push_back(m.dense());
  return out;
}

TileCount tile_count(const DetailMaps& maps) {
  TileCount c;
  for (const auto* v : {&maps.sparse_details, &maps.sparse_frames})
    for (const auto& m : *v) {
      c.kept += m.tiles_kept();
      c.total += m.tiles();
      c.dense_bytes += std::size_t(m.width()) * std::size_t(m.height()) *
                       std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
    }
  return c;
}

}  // namespace furrow::pipeline
