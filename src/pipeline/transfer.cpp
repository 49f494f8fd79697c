#include "furrow/pipeline/transfer.hpp"
#include "furrow/pipeline/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "binding_file.hpp"
#include "frame_details.hpp"
#include "frame_steps.hpp"
#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/free_memory.hpp"
#include "furrow/ops/gather.hpp"
#include "furrow/ops/quaternion_log_ops.hpp"
#include "furrow/pipeline/gather_views.hpp"
#include "furrow/pipeline/sparse_details.hpp"

namespace furrow::pipeline {

ops::CancelForm check_detail_maps(const std::vector<DetailMaps>& details,
                                  const std::vector<std::string>& detail_paths,
                                  const mesh::FaceTemplate& t) {
  ops::CancelForm form = ops::CancelForm::frame;
  for (std::size_t i = 0; i < details.size(); ++i) {
    const auto& d = details[i];
    if (d.scale_count() == 0)
      throw InputError("pipeline::prepare_transfer(): '" + detail_paths[i] +
                       "' has no detail layers");
    const int w = d.size(), h = d.sparse() ? d.sparse_details[0].height() : d.details[0].height();
    if (w != h)
      throw InputError("pipeline::prepare_transfer(): '" + detail_paths[i] + "' is " +
                       std::to_string(w) + " x " + std::to_string(h) +
                       ", expected a square atlas map");
    if (i > 0 && (w != details[0].size() || d.sigmas != details[0].sigmas))
      throw InputError("pipeline::prepare_transfer(): '" + detail_paths[i] +
                       "' has another size or other sigmas than '" + detail_paths[0] +
                       "'; expected detail maps extracted together");
    const auto tmpl = d.attributes.find("furrow.template");
    if (tmpl != d.attributes.end() && tmpl->second != t.name)
      throw InputError("pipeline::prepare_transfer(): '" + detail_paths[i] +
                       "' was made in the atlas of template '" + tmpl->second + "', expected '" +
                       t.name + "'");
    const auto cancel = d.attributes.find("furrow.cancel");
    if (cancel != d.attributes.end()) form = ops::parse_cancel_form(cancel->second);
  }
  return form;
}

bool taken_against_large_scale(const DetailMaps& details) {
  const auto it = details.attributes.find("furrow.large_scale");
  return it != details.attributes.end() && it->second != "none";
}

TransferSetup prepare_transfer(TransferSources sources) {
  if (!sources.face_template || !sources.neutral || !sources.neutral_atlas || !sources.target ||
      !sources.target_atlas)
    throw InternalError("pipeline::prepare_transfer(): a source is missing");
  if (sources.expressions.empty())
    throw InputError("pipeline::prepare_transfer(): no expressions; expected at least one");
  const mesh::FaceTemplate& t = *sources.face_template;
  const mesh::Mesh &neutral = *sources.neutral, &target = *sources.target;
  const mesh::Correspondence &neutral_atlas = *sources.neutral_atlas,
                             &target_atlas = *sources.target_atlas;
  const bool through_atlas = sources.through_atlas;
  std::vector<std::string> names, detail_paths;
  std::vector<DetailMaps> details;
  std::vector<mesh::Mesh> expressions;
  for (auto& e : sources.expressions) {
    names.push_back(e.name);
    detail_paths.push_back(e.details_source);
    details.push_back(std::move(e.details));
    expressions.push_back(std::move(e.mesh));
  }
  // What the transfer consumes: logs, held in the sources' precision, by tiles; each
  // expression's on its own host thread (they are independent: the same maps in any order).
  {
    const std::size_t n =
        std::min<std::size_t>(details.size(), std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(n);
    for (std::size_t k = 0; k < n; ++k)
      pool.emplace_back([&, k] {
        try {
          for (std::size_t i = k; i < details.size(); i += n) {
            details[i] = in_precision(as_logs(std::move(details[i])), sources.detail_precision);
            if (sources.sparse_bound_degrees >= 0 && details[i].scale_count() > 0)
              details[i] = sparse_details(std::move(details[i]), sources.sparse_bound_degrees);
          }
        } catch (...) {
          errors[k] = std::current_exception();
        }
      });
    for (auto& t : pool) t.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  }
  TransferSetup s;
  s.form = check_detail_maps(details, detail_paths, t);
  s.names = std::move(names);
  s.details = std::move(details);
  s.face_template = &t;
  s.target = target;
  s.target_atlas = target_atlas;
  s.skin = mesh::skin_triangles(target, target_atlas);
  mesh::Mesh tgt = target;
  s.shared_topology = !through_atlas && mesh::adopt_triangulation(tgt, neutral) &&
                      tgt.triangles == neutral.triangles;
  for (std::size_t i = 0; i < expressions.size(); ++i)
    if (!mesh::adopt_triangulation(expressions[i], neutral))
      throw InputError("pipeline::prepare_transfer(): expression '" + s.names[i] +
                       "' does not share the neutral's topology (its vertices or polygons differ)");
  if (sources.shapes) {
    if (sources.shapes->size() != expressions.size())
      throw InternalError(
          "pipeline::prepare_transfer(): " + std::to_string(sources.shapes->size()) +
          " shapes given for " + std::to_string(expressions.size()) + " expressions");
    for (const auto& shape : *sources.shapes)
      if (shape.size() != target.positions.size())
        throw InternalError("pipeline::prepare_transfer(): a given shape has " +
                            std::to_string(shape.size()) + " vertices, the target " +
                            std::to_string(target.positions.size()));
    s.shapes = *sources.shapes;
    return s;
  }
  const mesh::DeformationTransfer dt(s.shared_topology ? tgt : target);
  std::unique_ptr<mesh::AtlasTransfer> through;
  if (!s.shared_topology)
    through =
        std::make_unique<mesh::AtlasTransfer>(neutral_atlas, neutral, target_atlas, target, dt);
  for (std::size_t i = 0; i < expressions.size(); ++i)
    s.shapes.push_back(s.shared_topology
                           ? mesh::transfer_shared_topology(neutral, expressions[i], tgt, dt)
                           : through->transfer(expressions[i]));
  return s;
}

std::size_t TransferSetup::Binding::bytes() const {
  std::size_t maps = support.byte_size() + transfer.byte_size() + own_support.byte_size();
  for (const auto& m : region_weights) maps += m.byte_size();
  for (const auto& t : other_tiles)
    maps += t.own.bytes() + t.own_from_atlas.bytes() + t.own_support.byte_size();
  return atlas.bytes() + own.bytes() + own_from_atlas.bytes() + maps;
}

namespace detail {

bool tile_asked(const std::vector<int>& asked, int tile) {
  return asked.empty() || std::find(asked.begin(), asked.end(), tile) != asked.end();
}

}  // namespace detail

using detail::tile_asked;

TransferSetup::Binding make_binding(const TransferSetup& s, int size, int own, int padding,
                                    double feather, bool regional, const mesh::VertexFields* fields,
                                    const std::vector<int>& udim_tiles) {
  mesh::VertexFields computed;
  if (!fields) {
    computed = mesh::vertex_fields(s.target_atlas, *s.face_template, feather);
    fields = &computed;
  }
  TransferSetup::Binding b;
  b.atlas = mesh::bind_atlas(s.target_atlas, size, padding);
  // What a bake of the target gives that its motion does not change: the support, and the
  // transfer and region weights interpolated from the per-vertex fields (the region weights
  // only where the frames weigh regions).
  b.support = mesh::coverage(b.atlas);
  b.transfer = mesh::gather_field(b.atlas, fields->transfer);
  if (regional)
    for (const auto& w : fields->region_weights)
      b.region_weights.push_back(mesh::gather_field(b.atlas, w));
  if (own > 0) {
    std::vector<int> tiles{mesh::k_first_udim};
    for (int tile : mesh::udim_tiles(s.target))
      if (tile != mesh::k_first_udim && tile_asked(udim_tiles, tile)) tiles.push_back(tile);
    auto tables = mesh::bind_resample(s.target_atlas, tiles, own, size, size, 0);
    b.own = mesh::bind_own_uvs(s.target, own, padding, &s.skin);
    b.own_from_atlas = std::move(tables[0]);
    b.own_support = mesh::coverage(b.own);
    for (std::size_t i = 1; i < tiles.size(); ++i) {
      TransferSetup::Binding::OwnTile t;
      t.tile = tiles[i];
      t.own = mesh::bind_own_uvs(s.target, own, padding, &s.skin, tiles[i]);
      t.own_from_atlas = std::move(tables[i]);
      t.own_support = mesh::coverage(t.own);
      b.other_tiles.push_back(std::move(t));
    }
  }
  return b;
}

namespace detail {

const mesh::VertexFields* target_fields(const TransferSetup& s, double feather) {
  if (!s.target_fields) return nullptr;
  std::lock_guard<std::mutex> lock(s.target_fields->mutex);
  auto it = s.target_fields->by_feather.find(feather);
  if (it == s.target_fields->by_feather.end())
    it = s.target_fields->by_feather
             .emplace(feather, mesh::vertex_fields(s.target_atlas, *s.face_template, feather))
             .first;
  return &it->second;  // std::map nodes stay put
}

void turn_by_head(map::Map& m, const mesh::Similarity& head) {
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      const mesh::Vec3 n = head.rotate({m.get(x, y, 0), m.get(x, y, 1), m.get(x, y, 2)});
      for (int k = 0; k < 3; ++k) m.set(x, y, k, float(n[std::size_t(k)]));
    }
}

std::shared_ptr<const TransferSetup::Binding> bound_target(graph::Executor& ex,
                                                           const TransferSetup& s, int size,
                                                           int own, const TransferOptions& o,
                                                           bool has_own,
                                                           const mesh::VertexFields* fields) {
  std::lock_guard<std::mutex> lock(s.bindings->mutex);
  const bool regional = !o.region_weights.empty();
  // The UDIM tiles bound: 1001 and those asked for that the target has; none asked: all (the
  // empty list).
  std::vector<int> tiles;
  if (has_own && !o.udim_tiles.empty()) {
    tiles.push_back(mesh::k_first_udim);
    for (int tile : mesh::udim_tiles(s.target))
      if (tile != mesh::k_first_udim && tile_asked(o.udim_tiles, tile)) tiles.push_back(tile);
  }
  const auto key = std::make_tuple(size, has_own ? own : 0, o.padding, o.feather, regional, tiles);
  const auto it = s.bindings->by_key.find(key);
  if (it != s.bindings->by_key.end()) return it->second;
  // From the setup cache where an earlier process bound the target for these options.
  std::string tile_names;
  for (int tile : tiles) tile_names += "-" + std::to_string(tile);
  char name[160];
  std::snprintf(name, sizeof name, "binding-%d-%d-%d-%.17g-%d%s.bin", size, has_own ? own : 0,
                o.padding, o.feather, regional ? 1 : 0,
                tile_names.empty() ? "" : ("-tiles" + tile_names).c_str());
  const std::string file =
      s.binding_folder.empty() ? "" : (std::filesystem::path(s.binding_folder) / name).string();
  if (!file.empty()) {
    auto read = std::make_shared<TransferSetup::Binding>();
    const graph::HostSpan span(ex, "read the target's binding", graph::HostSpan::Kind::work);
    if (detail::read_binding_file(file, *read)) {
      s.bindings->by_key.emplace(key, read);
      return read;
    }
  }
  const graph::HostSpan span(ex, "bind the target", graph::HostSpan::Kind::work);
  auto b = std::make_shared<TransferSetup::Binding>(
      make_binding(s, size, has_own ? own : 0, o.padding, o.feather, regional, fields, tiles));
  map::return_free_memory();  // the rasterizations' per-texel scratch (2 GB at 8192)
  s.bindings->by_key.emplace(key, b);
  // A cache: a binding that cannot be written is made again by the next process.
  if (!file.empty()) detail::write_binding_file(file, *b);
  return b;
}

void require_capture(const TransferSetup& s, const CaptureFrame& capture) {
  if (capture.unposed.size() != s.target.positions.size())
    throw InputError("pipeline::transfer_frame(): the capture frame has " +
                     std::to_string(capture.unposed.size()) + " vertices, expected " +
                     std::to_string(s.target.positions.size()) + " (the target's)");
}

}  // namespace detail

using detail::require_capture;

namespace {

// The blend of the transferred shapes (deformation transfer is linear).
std::vector<mesh::Vec3> blend_shapes(const TransferSetup& s, const std::vector<float>& weights) {
  std::vector<mesh::Vec3> p = s.target.positions;
  for (std::size_t i = 0; i < weights.size(); ++i)
    for (std::size_t v = 0; v < p.size(); ++v)
      for (int c = 0; c < 3; ++c)
        p[v][std::size_t(c)] +=
            weights[i] * (s.shapes[i][v][std::size_t(c)] - s.target.positions[v][std::size_t(c)]);
  return p;
}

}  // namespace

std::vector<mesh::Vec3> frame_positions(const TransferSetup& s, const std::vector<float>& weights,
                                        const CaptureFrame* capture) {
  if (capture) {
    require_capture(s, *capture);
    std::vector<mesh::Vec3> p = capture->unposed;
    for (auto& v : p) v = capture->head.apply(v);  // as transfer_frame's step 5 turns them
    return p;
  }
  if (weights.size() != s.names.size() || s.shapes.size() != s.names.size())
    throw InternalError("pipeline::frame_positions(): " + std::to_string(weights.size()) +
                        " weights for " + std::to_string(s.names.size()) + " expressions");
  return blend_shapes(s, weights);
}

TransferResult transfer_frame(const ops::Target& target, const TransferSetup& s,
                              const std::vector<float>& weights, const TransferOptions& o,
                              const CaptureFrame* capture) {
  const detail::ActiveWeights aw = detail::active_weights(s, weights, o);
  const std::vector<std::size_t>& active = aw.active;
  const std::vector<std::vector<float>>& weight_rows = aw.rows;
  TransferResult r;
  // Each step's host work in the trace (graph/host_span.hpp), beside the ops' device tasks.
  graph::Executor& ex = target.executor();
  using graph::HostSpan;
  // 1. Large scale: the blend of the transferred shapes (deformation transfer is linear).
  if (capture) {
    require_capture(s, *capture);
    r.deformed = capture->unposed;
  } else {
    const HostSpan span(ex, "blend the shapes", HostSpan::Kind::work);
    r.deformed = blend_shapes(s, weights);
  }
  // 2. The deformed target's normals in the atlas, at the details' size: gathered through the
  // setup's binding of the target (the default), or by corresponding and baking it anew.
  mesh::Mesh deformed = s.target;
  deformed.positions = r.deformed;
  const int size = s.details[0].size();
  const int own = o.own_size > 0 ? o.own_size : size;
  const bool has_own = s.target_atlas.mesh.has_uvs() && deformed.has_uvs();
  const mesh::VertexFields* fields = detail::target_fields(s, o.feather);
  std::shared_ptr<const TransferSetup::Binding> binding;
  std::optional<mesh::Correspondence> c;
  std::optional<mesh::BakedMaps> baked;
  std::vector<mesh::Vec3> input_normals;
  map::Map atlas_normal;  // 3 channels, where the host bakes or gathers
  map::Map n4;            // (n, support), as apply takes them
  if (!o.reference) {
    binding = detail::bound_target(ex, s, size, own, o, has_own, fields);
    r.binding = binding;
    // Per frame on the host only what moves: the vertex normals, carried to the cut mesh's
    // working vertices; the gather itself on the device, with the support (the binding's
    // coverage), so that no host pass makes (n, support).
    input_normals = graph::in_span(ex, "the deformed target's normals", HostSpan::Kind::work,
                                   [&] { return mesh::vertex_normals(deformed); });
    const std::vector<mesh::Vec3> working = mesh::working_normals(s.target_atlas, input_normals);
    const auto host_gather = [&] { return mesh::gather_normals(binding->atlas, working); };
    if (o.host_gathers) {
      atlas_normal =
          graph::in_span(ex, "gather the deformed target", HostSpan::Kind::work, host_gather);
    } else {
      const HostSpan span(ex, "gather the deformed target", HostSpan::Kind::stage);
      try {
        n4 = ops::gather_normals(target, gather_view(binding->atlas), float_vectors(working), true);
      } catch (const graph::BudgetError&) {
        atlas_normal = host_gather();  // the whole map's tables exceed the device's budget
      }
    }
  } else {
    c = graph::in_span(ex, "correspond the deformed target", HostSpan::Kind::work, [&] {
      return mesh::correspond_like(deformed, s.target_atlas, "the deformed target");
    });
    mesh::BakeOptions bo;
    bo.size = size;
    bo.padding = o.padding;
    bo.feather = o.feather;
    bo.fields = fields;
    baked = graph::in_span(ex, "bake the deformed target", HostSpan::Kind::work, [&] {
      return mesh::bake(*c, *s.face_template, bo, "the deformed target");
    });
    atlas_normal = baked->normal;
  }
  const map::Map& support = binding ? binding->support : baked->support;
  const map::Map& transfer_weight = binding ? binding->transfer : baked->transfer;
  const std::vector<map::Map>& region_weights =
      binding ? binding->region_weights : baked->region_weights;
  if (n4.empty()) n4 = mesh::normal_and_support(atlas_normal, support);
  // 3. Details per scale: blended over the expressions, gained, carried into the target's
  // frame (frame form), composed (coarsest applied first) and applied under the transfer weight;
  // for the own UVs, the rotation that applying turns each normal by (step 4).
  const std::size_t scales = s.details[0].scale_count();
  const bool atlas_out = !(o.own_uv_map_only && has_own);
  map::Map rotation;  // the details' rotation in the atlas, 4 channels; none without details
  // A stage: the device runs the details' ops inside it.
  std::optional<HostSpan> details_span;
  details_span.emplace(ex, "the details", HostSpan::Kind::stage);
  if (active.empty()) {
    if (atlas_out) r.normal_atlas = n4;  // no details in this frame: the large scale as it is
  } else if (!o.reference) {
    detail::FrameDetails fd;
    fd.n4 = &n4;
    fd.size = n4.width();
    fd.transfer = &transfer_weight;
    fd.regions = o.region_weights.empty() ? nullptr : &region_weights;
    for (std::size_t i : active) {
      fd.details.push_back(&s.details[i]);
      fd.to_large_scale.push_back(taken_against_large_scale(s.details[i]));
    }
    fd.weights = weight_rows;
    fd.frame_form = s.form == ops::CancelForm::frame;
    fd.mode = o.mode;
    fd.gains = o.gains;
    fd.normals = atlas_out;
    fd.rotation = has_own;
    detail::FrameDetailsMaps made = detail::frame_details(target, fd, o.numerics, o.schedule);
    r.normal_atlas = std::move(made.normal);
    rotation = std::move(made.rotation);
  } else {
    ScaleStack target_scales;
    if (s.form == ops::CancelForm::frame) {
      ExtractOptions eo;
      eo.sigmas = s.details[0].sigmas;
      eo.numerics = o.numerics;
      eo.schedule = o.schedule;
      target_scales = build_scales(target, atlas_normal, &support, eo);
    }
    // Per scale, on the details' logs: carried into the target's frame (a rotation of the log
    // vector), blended (a weighted sum), gained (a scale) and turned into a quaternion by one
    // exp per texel (ops/quaternion_log_ops.hpp).
    // Details held by tiles, dense again for the one-call ops.
    std::vector<DetailMaps> held(s.details.size());
    for (std::size_t i : active) held[i] = dense_details(s.details[i]);
    std::vector<map::Map> per_scale;
    for (std::size_t sc = 0; sc < scales; ++sc) {
      std::vector<map::Map> carried;
      for (std::size_t i : active) {
        const map::Map& l = held[i].details[sc];
        if (s.form == ops::CancelForm::frame && sc < held[i].frames.size())
          carried.push_back(
              ops::frame_carry_log(target, l, held[i].frames[sc],
                                   taken_against_large_scale(s.details[i]) && sc + 1 == scales
                                       ? target_scales.normals[0]
                                       : target_scales.normals[sc + 1],
                                   o.numerics, o.schedule));
        else
          carried.push_back(l);
      }
      ops::BlendLogsInput in;
      in.logs = std::move(carried);
      in.mode = o.mode;
      in.gain = sc < o.gains.size() ? o.gains[sc] : 1.0f;
      in.weights = weight_rows;
      if (!o.region_weights.empty()) in.regions = region_weights;
      per_scale.push_back(ops::blend_logs(target, in, o.numerics, o.schedule));
    }
    const map::Map Q = ops::compose(target, per_scale, o.numerics, o.schedule);
    r.normal_atlas = ops::apply(target, n4, Q, &transfer_weight, o.numerics, o.schedule)
                         .converted(map::Precision::f32);
    if (has_own)
      rotation = ops::weighted_rotation(target, n4, Q, &transfer_weight, o.numerics, o.schedule)
                     .converted(map::Precision::f32);
  }
  details_span.reset();
  if (o.own_uv_map_only && has_own)
    n4 = map::Map();
  else
    r.large_scale_atlas = std::move(n4);
  // 4. Into the target's own UVs, per UDIM tile (1001 in normal_own, the others in
  // other_tiles): the deformed target's own normals (its own-UV bake: the back of the head, the
  // neck, inside the mouth and the tiles of the eyes and teeth too, so the maps are whole),
  // turned by the details' rotation resampled from the atlas. Resampling the rotation rather
  // than the turned normals keeps the large scale the own bake's exactly, where two sides of a
  // fold lie close in the atlas (docs/method.md 4.2). Through the binding in two passes: every
  // tile's rotation resampled, after which the atlas rotation goes, then every tile's own
  // normals gathered and turned; so a frame holds two whole maps at a time, not three.
  struct TileWork {
    int tile;
    const TransferSetup::Binding::OwnTile* bound;  // null: 1001, from the binding's own tables
    map::Map* normal;
    map::Map* large;
  };
  const auto asked = [&](int tile) { return tile_asked(o.udim_tiles, tile); };
  const bool on_device = !o.host_gathers;
  if (has_own) {
    const std::vector<int> tiles = mesh::udim_tiles(s.target);
    r.udim = tiles != std::vector<int>{mesh::k_first_udim};
    r.first_tile = asked(mesh::k_first_udim) && tiles.front() == mesh::k_first_udim;
    // The tiles' maps, placed before any is made (other_tiles does not grow after this).
    std::vector<TileWork> own_tiles;
    if (binding) {
      for (const auto& t : binding->other_tiles)
        if (asked(t.tile)) r.other_tiles.push_back({t.tile, {}, {}});
      own_tiles.push_back({mesh::k_first_udim, nullptr, &r.normal_own, &r.large_scale_own});
      std::size_t k = 0;
      for (const auto& t : binding->other_tiles)
        if (asked(t.tile)) {
          own_tiles.push_back(
              {t.tile, &t, &r.other_tiles[k].normal, &r.other_tiles[k].large_scale});
          ++k;
        }
    } else {
      for (int tile : tiles)
        if (tile != mesh::k_first_udim && asked(tile)) r.other_tiles.push_back({tile, {}, {}});
      own_tiles.push_back({mesh::k_first_udim, nullptr, &r.normal_own, &r.large_scale_own});
      for (auto& t : r.other_tiles)
        own_tiles.push_back({t.tile, nullptr, &t.normal, &t.large_scale});
    }
    const auto from_atlas = [&](const TileWork& t) -> const mesh::ResampleTable& {
      return t.bound ? t.bound->own_from_atlas : binding->own_from_atlas;
    };
    const auto own_table = [&](const TileWork& t) -> const mesh::TexelBinding& {
      return t.bound ? t.bound->own : binding->own;
    };
    const auto own_support = [&](const TileWork& t) -> const map::Map& {
      return t.bound ? t.bound->own_support : binding->own_support;
    };
    // Pass 1: the rotation resampled (on the device; on the host where the whole maps exceed
    // its memory budget). Unbound, unpadded: texels the atlas does not cover keep the own
    // normals below (padded), not a rotation extrapolated from the atlas's border. A frame
    // without details has no rotation: its maps are the own normals.
    if (!rotation.empty()) {
      const HostSpan span(ex, "into the own UVs",
                          binding && on_device ? HostSpan::Kind::stage : HostSpan::Kind::work);
      for (const TileWork& t : own_tiles) {
        if (!binding) {
          *t.normal = mesh::resample_to_own_uvs(*c, rotation, own, 0, "the target", t.tile);
          continue;
        }
        if (on_device) try {
            *t.normal = ops::resample_into_own_uvs(target, resample_view(from_atlas(t)), rotation);
            continue;
          } catch (const graph::BudgetError&) {
          }
        *t.normal = mesh::resample(from_atlas(t), rotation);
      }
    }
    rotation = map::Map();
    // Pass 2: the own normals, turned by the resampled rotation.
    const HostSpan span(ex, "the own normals turned by the details",
                        binding && on_device ? HostSpan::Kind::stage : HostSpan::Kind::work);
    const auto complete = [&](const TileWork& t) {
      if (binding && on_device) try {
          *t.large = ops::rotate_own_normals(target, *t.normal, gather_view(own_table(t)),
                                             float_vectors(input_normals));
          return;
        } catch (const graph::BudgetError&) {
        }
      if (binding) {
        *t.large = mesh::normal_and_support(mesh::gather_normals(own_table(t), input_normals),
                                            own_support(t));
      } else {
        mesh::BakeOptions ob;
        ob.size = own;
        ob.padding = o.padding;
        ob.on_top = &s.skin;
        ob.tile = t.tile;
        *t.large = mesh::bake_own_uvs(deformed, *s.face_template, ob, "the deformed target")
                       .normal_and_support();
      }
      mesh::rotate_own_normals(*t.normal, *t.large);
    };
    for (const TileWork& t : own_tiles) {
      complete(t);
      if (o.own_uv_map_only) *t.large = map::Map();  // the own normals went into t.normal
    }
  }
  if (o.own_uv_map_only && has_own) {
    r.normal_atlas = map::Map();
    r.large_scale_own = map::Map();
    for (auto& t : r.other_tiles) t.large_scale = map::Map();
  }
  // 5. A capture frame: everything turned by its head motion.
  if (capture) {
    const HostSpan span(ex, "turn by the head", HostSpan::Kind::work);
    for (auto& p : r.deformed) p = capture->head.apply(p);
    std::vector<map::Map*> turned{&r.large_scale_atlas, &r.normal_atlas, &r.normal_own,
                                  &r.large_scale_own};
    for (auto& t : r.other_tiles) turned.insert(turned.end(), {&t.normal, &t.large_scale});
    for (map::Map* m : turned) detail::turn_by_head(*m, capture->head);
  }
  return r;
}

}  // namespace furrow::pipeline
