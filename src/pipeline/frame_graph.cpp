#include "furrow/pipeline/frame_graph.hpp"

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include "frame_details.hpp"
#include "frame_steps.hpp"
#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/ops/gather.hpp"
#include "furrow/pipeline/gather_views.hpp"

namespace furrow::pipeline {

namespace {

// One own-UV tile's maps while the graph runs.
struct TileMaps {
  int tile = 0;
  const mesh::ResampleTable* from_atlas = nullptr;
  const mesh::TexelBinding* own = nullptr;
  map::Map normal, large, tangent_space;
  PreparedFrame::Tile prepared;
};

// Whether every group of g fits some device's memory budget (else the executor would refuse it
// with graph::BudgetError, where the one-call ops fall back to the host).
bool fits_budget(const graph::TaskGraph& g, const graph::Executor& ex) {
  std::size_t most = 0;
  for (std::size_t d = 0; d < ex.devices().size(); ++d) most = std::max(most, ex.budget(d));
  return std::all_of(g.groups().begin(), g.groups().end(),
                     [&](const graph::TaskGraph::Group& group) { return group.bytes <= most; });
}

}  // namespace

std::optional<PreparedFrame> frame_in_one_graph(const ops::Target& target, const TransferSetup& s,
                                                const std::vector<float>& weights,
                                                const TransferOptions& o,
                                                const FrameOutputOptions& out,
                                                const CaptureFrame* capture, mesh::Mesh& mesh,
                                                std::vector<mesh::Tangent>& tangents) {
  const bool has_own = s.target_atlas.mesh.has_uvs() && s.target.has_uvs();
  if (o.reference || o.host_gathers || !has_own || !out.device) return std::nullopt;
  const detail::ActiveWeights aw = detail::active_weights(s, weights, o);
  if (capture) detail::require_capture(s, *capture);
  graph::Executor& ex = target.executor();
  const int size = s.details[0].size();
  const int own = o.own_size > 0 ? o.own_size : size;
  const auto binding =
      detail::bound_target(ex, s, size, own, o, has_own, detail::target_fields(s, o.feather));

  // The own-UV tiles written, as prepare_frame names them: 1001's where it is asked for (or
  // is the target's only tile), then the other tiles bound.
  const std::vector<int> target_tiles = mesh::udim_tiles(s.target);
  const bool udim = target_tiles != std::vector<int>{mesh::k_first_udim};
  const bool first_tile = detail::tile_asked(o.udim_tiles, mesh::k_first_udim) &&
                          target_tiles.front() == mesh::k_first_udim;
  std::vector<TileMaps> tiles;
  tiles.reserve(1 + binding->other_tiles.size());
  if (first_tile || !udim)
    tiles.push_back({mesh::k_first_udim, &binding->own_from_atlas, &binding->own, {}, {}, {}, {}});
  for (const auto& t : binding->other_tiles)
    if (detail::tile_asked(o.udim_tiles, t.tile))
      tiles.push_back({t.tile, &t.own_from_atlas, &t.own, {}, {}, {}, {}});
  const bool tangent_space = !tiles.empty() && out.tangent_space;
  // The tangent-space maps through the own-UV binding (prepare_frame's condition for it).
  for (const TileMaps& t : tiles)
    if (tangent_space && (t.own->size != own || t.own->padding != out.padding)) return std::nullopt;

  // What moves, on the host: the vertex normals (of the unposed capture frame, which the maps
  // are made for and then turned by the head), carried to the cut mesh's working vertices, and
  // the frame's tangent frames as the device takes them.
  if (mesh.positions.empty()) mesh = deformed_mesh(s.target, frame_positions(s, weights, capture));
  std::vector<mesh::Tangent> made_tangents;
  std::vector<mesh::Vec3> input_normals;
  if (!capture && mesh.normals.size() == mesh.positions.size()) {
    input_normals = mesh.normals;  // deformed_mesh's: mesh::vertex_normals of the same positions
  } else {
    mesh::Mesh moved = s.target;
    moved.positions = capture ? capture->unposed : mesh.positions;
    input_normals = mesh::vertex_normals(moved);
  }
  const auto working = float_vectors(mesh::working_normals(s.target_atlas, input_normals));
  const auto own_normals = float_vectors(input_normals);
  const bool bind = out.tangents == TangentBasis::bind_pose;
  DeviceTangentFrames frames;
  if (tangent_space) {
    if (tangents.empty() && !(bind && out.bind_pose_tangents))
      made_tangents = bind ? bind_pose_tangents(s.target) : mesh::mikktspace_tangents(mesh);
    frames = device_tangent_frames(mesh, bind && out.bind_pose_tangents
                                             ? *out.bind_pose_tangents
                                             : (made_tangents.empty() ? tangents : made_tangents));
  }

  graph::TaskGraph g;
  // 1. The deformed target's normals gathered in the atlas with their support.
  // A device task that reads a host map made by a device task before it follows a host task
  // between them, which waits for the making to complete: a device task waits only for the
  // enqueueing of its predecessors on its device, and a gather copies its inputs when enqueued
  // (where the device does not work in the host's memory).
  const auto on_host = [&g](const std::string& what, const std::vector<graph::Task>& after) {
    auto t = g.host(what, [] {});
    for (graph::Task a : after) a.precede(t);
    return t;
  };
  // 2. The details, in bands: the rotation they turn the atlas's normals by (a frame without
  // details has none, and needs no atlas map: its own-UV maps are the own normals).
  map::Map n4;
  map::Map* atlas = nullptr;
  std::vector<graph::Task> atlas_made;
  detail::FrameDetailsWork work;
  map::Map atlas_f32;
  if (!aw.active.empty()) {
    const graph::Task gather = on_host(
        "the large scale in the atlas on the host",
        {ops::gather_normals_task(target, g, gather_view(binding->atlas), working, true, n4)});
    detail::FrameDetails fd;
    fd.n4 = &n4;
    fd.size = size;
    fd.transfer = &binding->transfer;
    fd.regions = o.region_weights.empty() ? nullptr : &binding->region_weights;
    for (std::size_t i : aw.active) {
      fd.details.push_back(&s.details[i]);
      fd.to_large_scale.push_back(taken_against_large_scale(s.details[i]));
    }
    fd.weights = aw.rows;
    fd.frame_form = s.form == ops::CancelForm::frame;
    fd.mode = o.mode;
    fd.gains = o.gains;
    fd.normals = false;
    fd.rotation = true;
    std::vector<graph::Task> bands;
    try {
      bands = detail::add_frame_details(target, g, fd, o.numerics, o.schedule, work, {gather});
    } catch (const graph::BudgetError&) {
      return std::nullopt;
    }
    // The large scale goes once every band has read it.
    auto n4_done = g.host("the large scale in the atlas goes", [&] {
      n4 = map::Map();
      work.n4_storage = map::Map();
    });
    for (graph::Task b : bands) b.precede(n4_done);
    atlas = &work.rotation;
    if (o.numerics.storage == map::Precision::f32) {
      atlas_made = {on_host("the atlas rotation on the host", bands)};
    } else {
      auto widen = g.host("the atlas rotation to float", [&] {
        atlas_f32 = work.rotation.converted(map::Precision::f32);
        work.rotation = map::Map();
      });
      for (graph::Task b : bands) b.precede(widen);
      atlas = &atlas_f32;
      atlas_made = {widen};
    }
  }
  // 3. Per own-UV tile: the rotation resampled, then the own normals gathered and turned by it
  // (docs/method.md 4.2); turned by a capture's head; its tangent-space map encoded; both maps
  // to the files' precision. A device task makes its output when it is enqueued, so that the
  // tiles' own normals and tangent-space maps are not all made at once (7 tiles at 4096: 1.9 GB
  // each), tile k's turning waits for tile k - 2's own normals to go, and its encoding for tile
  // k - 2's floats to go.
  constexpr std::size_t k_tiles_at_once = 2;
  std::vector<graph::Task> own_gone, floats_gone;
  std::vector<graph::Task> resamples;
  if (atlas) {
    for (TileMaps& t : tiles) {
      resamples.push_back(ops::resample_into_own_uvs_task(target, g, resample_view(*t.from_atlas),
                                                          *atlas, t.normal));
      for (graph::Task a : atlas_made) a.precede(resamples.back());
    }
    // (Tasks are added in order: the edges point forward.)
    auto atlas_done = g.host("the atlas rotation goes", [atlas] { *atlas = map::Map(); });
    for (graph::Task a : atlas_made) a.precede(atlas_done);
    for (graph::Task r : resamples) r.precede(atlas_done);
  }
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    TileMaps& t = tiles[k];
    std::optional<graph::Task> resampled;
    if (atlas) resampled = on_host("tile " + std::to_string(t.tile) + " resampled", {resamples[k]});
    auto complete = ops::rotate_own_normals_task(target, g, t.normal, gather_view(*t.own),
                                                 own_normals, t.large);
    if (resampled) resampled->precede(complete);
    if (k >= k_tiles_at_once) own_gone[k - k_tiles_at_once].precede(complete);
    auto own_done = g.host("tile " + std::to_string(t.tile) + "'s own normals go", [&t, capture] {
      t.large = map::Map();
      if (capture) detail::turn_by_head(t.normal, capture->head);
    });
    complete.precede(own_done);
    own_gone.push_back(own_done);
    graph::Task last = own_done;
    std::vector<graph::Task> to_file;
    if (tangent_space) {
      last = ops::tangent_space_map_task(target, g, gather_view(*t.own), frames.tangents,
                                         frames.corner_normal, frames.unit_normals, t.normal,
                                         out.green == mesh::GreenAxis::y_down, t.tangent_space);
      own_done.precede(last);
      if (k >= k_tiles_at_once) floats_gone[k - k_tiles_at_once].precede(last);
      auto ts_half = g.host(
          "tile " + std::to_string(t.tile) + "'s tangent-space map to file",
          [&t, &out] { t.prepared.tangent_space = at_file_precision(t.tangent_space, out); });
      last.precede(ts_half);
      to_file.push_back(ts_half);
    }
    auto half = g.host("tile " + std::to_string(t.tile) + "'s normal map to file", [&t, &out] {
      t.prepared.tile = t.tile;
      t.prepared.normal = at_file_precision(t.normal, out);
    });
    last.precede(half);
    to_file.push_back(half);
    floats_gone.push_back(on_host("tile " + std::to_string(t.tile) + "'s floats gone", to_file));
  }
  if (!fits_budget(g, ex)) return std::nullopt;
  target.run(g);

  PreparedFrame f;
  f.tiled = udim;
  f.mesh = std::move(mesh);
  mesh = mesh::Mesh();
  tangents.clear();
  for (TileMaps& t : tiles) f.tiles.push_back(std::move(t.prepared));
  return f;
}

}  // namespace furrow::pipeline
