#include "furrow/pipeline/render.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/pipeline/preview.hpp"

namespace furrow::pipeline {

double render_sequence(const ops::Target& target, const TransferSetup& setup,
                       const LoadedSequence& source, const RenderOptions& options,
                       const RenderCallbacks& callbacks) {
  const auto& s = source.sequence;
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (!std::filesystem::is_directory(options.out_dir))
    throw OutputError("pipeline::render_sequence(): cannot create the folder '" + options.out_dir +
                      "'");
  write_weights_csv((std::filesystem::path(options.out_dir) / "weights.csv").string(), s);
  auto output = options.output;
  output.padding = options.transfer.padding;
  const auto start = std::chrono::steady_clock::now();
  if (callbacks.progress) callbacks.progress(0, s.size(), "");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (callbacks.cancelled && callbacks.cancelled())
      throw Error(ExitCode::cancelled, "cancelled after " + std::to_string(i) + " of " +
                                           std::to_string(s.size()) + " frames");
    auto to = options.transfer;
    const auto rm = s.region_map(i);
    if (!rm.empty()) to.region_weights = rm;
    const auto c = source.capture.find(s.frames[i]);
    const CaptureFrame* capture = c == source.capture.end() ? nullptr : &c->second;
    const std::string frame = "frame " + std::to_string(s.frames[i]);
    const auto r = graph::in_span(target.executor(), frame, graph::HostSpan::Kind::stage, [&] {
      return transfer_frame(target, setup, s.weights[i], to, capture);
    });
    output.attributes = options.attributes;
    output.attributes["furrow.version"] = FURROW_VERSION;
    output.attributes["furrow.sequence"] = s.source;
    output.attributes["furrow.frame"] = std::to_string(s.frames[i]);
    output.attributes["furrow.template"] = setup.face_template->name;
    graph::in_span(target.executor(), "write " + frame, graph::HostSpan::Kind::work, [&] {
      write_frame(options.out_dir, s.frames[i], setup.target, r, output, &setup.skin);
    });
    if (callbacks.progress)
      callbacks.progress(i + 1, s.size(), "frame " + std::to_string(s.frames[i]));
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void write_transfer_sheet(const ops::Target& target, const TransferSetup& setup,
                          const TransferOptions& options, const std::vector<std::string>& names,
                          const std::string& title_name, const std::string& path, int cell) {
  std::vector<map::Map> images;
  std::vector<std::vector<std::pair<std::size_t, std::string>>> layout;  // image index, label
  images.reserve(8 * 8);
  // The heat maps' top: the 99th percentile angle over every expression and scale, rounded
  // up, so that the sheet's colours mean the same in every row.
  std::vector<const map::Map*> all;
  for (const auto& d : setup.details)
    for (const auto& q : d.details) all.push_back(&q);
  const float top = std::max(0.5f, std::ceil(angle_percentile(all, 99.0, 16)));
  const std::size_t shown = std::min<std::size_t>(names.size(), 8);
  for (std::size_t k = 0; k < shown; ++k) {
    const auto it = std::find(setup.names.begin(), setup.names.end(), names[k]);
    if (it == setup.names.end())
      throw InputError("pipeline::write_transfer_sheet(): the preview names '" + names[k] +
                       "', which is not an expression of the example set");
    const std::size_t e = std::size_t(it - setup.names.begin());
    std::vector<float> w(setup.names.size(), 0.0f);
    w[e] = 1.0f;
    const auto r = transfer_frame(target, setup, w, options);
    std::vector<std::pair<std::size_t, std::string>> row;
    const bool own = !r.normal_own.empty();
    images.push_back(shade_normals(own ? r.large_scale_own : r.large_scale_atlas));
    row.push_back({images.size() - 1, names[k] + "\nlarge scale only"});
    images.push_back(shade_normals(own ? r.normal_own : r.normal_atlas));
    row.push_back({images.size() - 1, names[k] + "\ntransferred"});
    for (std::size_t sc = 0; sc < setup.details[e].details.size(); ++sc) {
      images.push_back(angle_heat(setup.details[e].details[sc], top));
      char label[64];
      std::snprintf(label, sizeof label, "detail s%zu\nsigma %g (atlas)", sc + 1,
                    double(setup.details[e].sigmas[sc]));
      row.push_back({images.size() - 1, label});
    }
    layout.push_back(std::move(row));
  }
  const map::Map legend = heat_legend(cell, cell / 8);
  std::vector<std::vector<SheetCell>> rows;
  for (const auto& r : layout) {
    std::vector<SheetCell> cells;
    for (const auto& [i, label] : r) cells.push_back({&images[i], label});
    rows.push_back(std::move(cells));
  }
  char title[160];
  std::snprintf(title, sizeof title, "%s - heat maps 0 to %g deg", title_name.c_str(), double(top));
  rows.push_back({{&legend, "heat: 0 to " + std::to_string(int(top)) + " deg"}});
  map::write_png(path, contact_sheet(rows, cell, title), 8, map::Encoding::value);
}

}  // namespace furrow::pipeline
