#include "furrow/pipeline/render.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/content_hash.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/pipeline/frame_graph.hpp"
#include "furrow/pipeline/frame_record.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/sparse_details.hpp"

namespace furrow::pipeline {

namespace {

// What else makes a capture frame besides its weights: its unposed shape and head motion.
std::string capture_fingerprint(const CaptureFrame& c) {
  map::Sha256 h;
  h.update(c.unposed.data(), c.unposed.size() * sizeof(mesh::Vec3));
  h.update(c.head.rotation.data(), sizeof c.head.rotation);
  h.update(&c.head.scale, sizeof c.head.scale);
  h.update(&c.head.translation, sizeof c.head.translation);
  return h.hex();
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

}  // namespace

std::string frame_list_text(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += std::to_string(frames[i]);
    if (j > i) out += "-" + std::to_string(frames[j]);
    i = j + 1;
  }
  return out;
}

RenderSummary render_sequence(const ops::Target& target, const TransferSetup& setup,
                              const LoadedSequence& source, const RenderOptions& options,
                              const RenderCallbacks& callbacks) {
  const auto& s = source.sequence;
  map::make_output_folder(options.out_dir, "pipeline::render_sequence()");
  if (options.frames_in_flight < 1)
    throw UsageError("pipeline::render_sequence(): " + std::to_string(options.frames_in_flight) +
                     " frames in flight, expected 1 or more");
  const bool records = !options.settings.empty();
  const auto say = [&](const std::string& line) {
    if (callbacks.log) callbacks.log(line);
  };
  // The frames to make: those asked for, less (with records) those complete already.
  std::vector<std::size_t> asked = options.only;
  if (options.only.empty())
    for (std::size_t i = 0; i < s.size(); ++i) asked.push_back(i);
  std::vector<std::string> settings(s.size());
  std::vector<std::size_t> todo;
  RenderSummary summary;
  std::vector<int> kept;
  for (std::size_t i : asked) {
    if (i >= s.size())
      throw UsageError("pipeline::render_sequence(): frame index " + std::to_string(i) + " of " +
                       std::to_string(s.size()));
    if (!records) {
      todo.push_back(i);
      continue;
    }
    const auto c = source.capture.find(s.frames[i]);
    settings[i] = frame_settings(options.settings, s, i,
                                 c == source.capture.end() ? "" : capture_fingerprint(c->second));
    const FrameCheck check = options.overwrite
                                 ? FrameCheck{FrameState::missing, ""}
                                 : check_frame(options.out_dir, s.frames[i], settings[i]);
    if (check.state == FrameState::complete) {
      kept.push_back(s.frames[i]);
      continue;
    }
    if (check.state != FrameState::missing) {
      say("frame " + std::to_string(s.frames[i]) + " made again: " + check.why);
      ++summary.redone;
    }
    todo.push_back(i);
  }
  summary.kept = kept.size();
  if (!kept.empty())
    say(std::to_string(kept.size()) + " of " + std::to_string(asked.size()) +
        " frame(s) complete from an earlier run, kept: " + frame_list_text(kept));

  auto output = options.output;
  output.padding = options.transfer.padding;
  output.trace = &target.executor();
  if (options.write_steps_at_once) output.executor = &target.executor();
  if (!options.transfer.host_gathers && !options.transfer.reference) output.device = &target;
  // The bind pose's tangents do not move: made once for the take.
  if (!todo.empty() && output.tangent_space && output.tangents == TangentBasis::bind_pose &&
      !output.bind_pose_tangents && setup.target.has_uvs())
    output.bind_pose_tangents = std::make_shared<const std::vector<mesh::Tangent>>(
        graph::in_span(target.executor(), "the bind pose's tangents", graph::HostSpan::Kind::work,
                       [&] { return bind_pose_tangents(setup.target); }));
  if (!todo.empty() && !setup.target.has_uvs())
    say("the target has no UVs: each frame's normal map is written in furrow's atlas layout "
        "(normal_atlas.NNNN.exr, object space; the target's atlas mesh, furrow correspond's OBJ, "
        "is laid out in it), with no tangent-space map");
  const auto start = std::chrono::steady_clock::now();
  if (callbacks.progress) callbacks.progress(0, todo.size(), "");

  // The take as one graph (docs/architecture.md "One graph for a whole job"): per frame a host
  // task that makes its mesh and tangents, one that computes it (its device work a graph of its
  // own inside) and makes its maps ready for their files (the tangent-space map, half maps:
  // prepare_frame), and one that writes it. Frames are computed in order (one at a time on one
  // device), and written in order, so that the next frame's compute overlaps this frame's
  // encoding and its mesh and tangents (host work) overlap the frame before's compute; frame
  // i + K starts after frame i's writing, which bounds the frames whose maps are held to K.
  // With D devices, D frames are computed at once, frame i wholly on device i mod D
  // (graph::DevicePreference): their host work overlaps too, and each frame's bytes are those
  // of one device.
  const std::size_t k = std::size_t(options.frames_in_flight);
  const std::size_t devices = target.executor().devices().size();
  const std::size_t slots = std::min(k, std::max<std::size_t>(1, todo.size()));
  struct Held {
    mesh::Mesh mesh;
    std::vector<mesh::Tangent> tangents;
    std::optional<PreparedFrame> frame;
  };
  std::vector<Held> held(slots);
  const bool frame_tangents =
      output.tangent_space && output.tangents == TangentBasis::frame && setup.target.has_uvs();
  std::vector<std::chrono::steady_clock::time_point> began(todo.size());
  std::atomic<std::size_t> written{0};
  const auto cancelled = [&] {
    return Error(ExitCode::cancelled, "cancelled after " + std::to_string(written.load()) + " of " +
                                          std::to_string(todo.size()) + " frames");
  };
  graph::TaskGraph g;
  std::vector<graph::Task> computes, writes;
  computes.reserve(todo.size());
  writes.reserve(todo.size());
  const auto capture_of = [&](std::size_t i) -> const CaptureFrame* {
    const auto c = source.capture.find(s.frames[i]);
    return c == source.capture.end() ? nullptr : &c->second;
  };
  for (std::size_t n = 0; n < todo.size(); ++n) {
    const std::size_t i = todo[n];
    const std::string frame = "frame " + std::to_string(s.frames[i]);
    auto shape = g.host("the mesh of " + frame, [&, i, n] {
      // Asked once a frame, before its first task (its compute follows this task).
      if (callbacks.cancelled && callbacks.cancelled()) throw cancelled();
      began[n] = std::chrono::steady_clock::now();
      Held& h = held[n % slots];
      h.mesh =
          graph::in_span(target.executor(), "the frame's mesh", graph::HostSpan::Kind::work, [&] {
            return deformed_mesh(setup.target, frame_positions(setup, s.weights[i], capture_of(i)));
          });
      if (frame_tangents)
        h.tangents =
            graph::in_span(target.executor(), "the frame's tangents", graph::HostSpan::Kind::work,
                           [&] { return mesh::mikktspace_tangents(h.mesh); });
    });
    auto compute = g.host(frame, [&, i, n] {
      const graph::DevicePreference on_one_device(int(n % devices));
      auto to = options.transfer;
      to.own_uv_map_only = true;
      const auto rm = s.region_map(i);
      if (!rm.empty()) to.region_weights = rm;
      Held& h = held[n % slots];
      // One graph for the frame where it goes through the binding on the device; else the
      // ops one at a time, through the host where the device's budget does not hold them.
      auto one_graph = options.frame_ops_one_at_a_time
                           ? std::nullopt
                           : frame_in_one_graph(target, setup, s.weights[i], to, output,
                                                capture_of(i), h.mesh, h.tangents);
      if (one_graph) {
        h.frame = std::move(*one_graph);
        return;
      }
      auto r = transfer_frame(target, setup, s.weights[i], to, capture_of(i));
      // The writing needs the own-UV maps and the mesh: the atlas maps and the large scale go
      // while the frame is made (own_uv_map_only), or now; a target without UVs keeps its
      // atlas map, which is its frame's normal map then.
      if (setup.target.has_uvs()) r.normal_atlas = map::Map();
      r.large_scale_atlas = map::Map();
      r.large_scale_own = map::Map();
      h.frame = prepare_frame(setup.target, r, output, &setup.skin, std::move(h.mesh),
                              std::move(h.tangents));
      h.mesh = mesh::Mesh();
      h.tangents.clear();
    });
    auto write = g.host("write " + frame, [&, i, n, frame] {
      auto o = output;
      o.attributes = options.attributes;
      o.attributes["furrow.version"] = FURROW_VERSION;
      o.attributes["furrow.sequence"] = s.source;
      o.attributes["furrow.frame"] = std::to_string(s.frames[i]);
      o.attributes["furrow.template"] = setup.face_template->name;
      auto& slot = held[n % slots].frame;
      const auto files = write_prepared_frame(options.out_dir, s.frames[i], *slot, o);
      slot.reset();  // the maps go as soon as they are written
      const double took =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - began[n]).count();
      if (records) {
        // Last, so that a frame with a record has all its files whole (each renamed into place).
        FrameRecord r;
        r.frame = s.frames[i];
        r.settings = settings[i];
        r.seconds = took;
        r.names = s.names;
        r.weights = s.weights[i];
        if (i < s.region_weights.size()) {
          r.regions = s.regions;
          r.region_weights = s.region_weights[i];
        }
        write_frame_record(options.out_dir, std::move(r), files);
      }
      ++written;
      say(frame + " made in " + seconds_text(took));
      if (callbacks.progress) callbacks.progress(n + 1, todo.size(), frame);
    });
    shape.precede(compute);
    compute.precede(write);
    if (n >= devices) computes[n - devices].precede(compute);
    if (n > 0) writes.back().precede(write);
    if (n >= slots) writes[n - slots].precede(shape);
    computes.push_back(compute);
    writes.push_back(write);
  }
  if (!todo.empty()) {
    const auto stats = target.executor().run(g);
    stats.wait();
    // Cancelled through the executor's token (Ctrl-C, SIGTERM), the frames not yet started
    // never ran: not a finished take.
    if (stats.tasks_done != g.size()) throw cancelled();
  }
  summary.made = todo.size();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (records) {
    summary.weights_gathered = gather_weights(
        options.out_dir, options.take_frames.empty() ? s.frames : options.take_frames);
  } else {
    // Once every frame is made (a cancelled take's weights.csv would list frames it lacks).
    write_weights_csv((std::filesystem::path(options.out_dir) / "weights.csv").string(), s);
    summary.weights_gathered = true;
  }
  return summary;
}

void write_transfer_sheet(const ops::Target& target, const TransferSetup& setup,
                          const TransferOptions& options, const std::vector<std::string>& names,
                          const std::string& title_name, const std::string& path, int cell) {
  std::vector<map::Map> images;
  std::vector<std::vector<std::pair<std::size_t, std::string>>> layout;  // image index, label
  images.reserve(8 * 8);
  // The heat maps' top: the 99th percentile angle over every expression and scale, rounded
  // up, so that the sheet's colours mean the same in every row.
  // Details held by tiles are dense again for the sheet (at most what a dense setup holds).
  std::vector<DetailMaps> dense;
  dense.reserve(setup.details.size());
  for (const auto& d : setup.details) dense.push_back(dense_details(d));
  std::vector<const map::Map*> all;
  for (const auto& d : dense)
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
    for (std::size_t sc = 0; sc < dense[e].details.size(); ++sc) {
      images.push_back(angle_heat(dense[e].details[sc], top));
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
