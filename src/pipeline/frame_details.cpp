#include "frame_details.hpp"

#include <algorithm>

#include "furrow/error.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_log_ops.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/ops/tile_chain.hpp"

namespace furrow::pipeline::detail {
namespace {

// `m` in precision p: itself, or a converted copy kept in `keep`.
const map::Map* in_precision(const map::Map& m, map::Precision p, std::vector<map::Map>& keep) {
  if (m.precision() == p) return &m;
  keep.push_back(m.converted(p));
  return &keep.back();
}

}  // namespace

std::vector<graph::Task> add_frame_details(const ops::Target& target, graph::TaskGraph& graph,
                                           const FrameDetails& in, const ops::Numerics& nu,
                                           const ops::Schedule& sc, FrameDetailsWork& work,
                                           const std::vector<graph::Task>& n4_made) {
  if (in.details.empty() || !in.n4 || !in.transfer || in.size < 1 || !(in.normals || in.rotation))
    throw InternalError(
        "pipeline::frame_details(): nothing to transfer, a map is missing or nothing asked for");
  const map::Precision p = nu.storage;
  const int W = in.size, H = in.size;
  const std::size_t K = in.details.size(), scales = in.details[0]->scale_count();
  const std::vector<float>& sigmas = in.details[0]->sigmas;
  // The host maps the chains read, in the storage precision, once for the frame: the transfer
  // and region weights now (the setup's), n4 by a host task once it is made.
  std::vector<map::Map>& keep = work.keep;
  keep.clear();
  keep.reserve(1 + (in.regions ? in.regions->size() : 0));
  const map::Map* transfer = in_precision(*in.transfer, p, keep);
  std::vector<const map::Map*> regions;
  if (in.regions)
    for (const auto& r : *in.regions) regions.push_back(in_precision(r, p, keep));
  const map::Map* n4_s = in.n4;
  std::vector<graph::Task> n4_ready = n4_made;
  if (p != map::Precision::f32) {
    work.n4_storage = map::Map();
    auto convert = graph.host("n4 to the storage precision",
                              [&work, n4 = in.n4, p] { work.n4_storage = n4->converted(p); });
    for (graph::Task t : n4_made) t.precede(convert);
    n4_ready = {convert};
    n4_s = &work.n4_storage;
  }
  // The details as the setup holds them (half by default, TransferSources::detail_precision):
  // the chain's uploads bring each band to the storage precision on the device, so that no
  // host copy of every active expression's maps is made per frame.
  // Details held by tiles (pipeline/sparse_details.hpp) are expanded on the device, band by
  // band, from their stored tiles.
  auto upload_log = [&](ops::TileChain& chain, std::size_t k, std::size_t s, map::Rect core) {
    const DetailMaps& d = *in.details[k];
    return d.sparse() ? chain.upload_sparse(d.sparse_details[s], core, 3)
                      : chain.upload(d.details[s], core, 3, W);
  };
  auto upload_frame = [&](ops::TileChain& chain, std::size_t k, std::size_t s, map::Rect core) {
    const DetailMaps& d = *in.details[k];
    return d.sparse() ? chain.upload_sparse(d.sparse_frames[s], core, 4)
                      : chain.upload(d.frames[s], core, 4, W);
  };
  auto has_frame = [&](std::size_t k, std::size_t s) {
    const DetailMaps& d = *in.details[k];
    return in.frame_form && s < (d.sparse() ? d.sparse_frames.size() : d.frames.size());
  };
  // The target's normals at scale s carry the details into its frame, except a coarsest scale
  // taken against the large scale, which N_0 carries (docs/method.md 4.1): blurred only where
  // some expression reads them, so that the largest blur and its halo are not made for
  // nothing where every expression has a large scale.
  const auto carried_by_n0 = [&](std::size_t k, std::size_t s) {
    return in.to_large_scale[k] && s + 1 == scales;
  };
  std::vector<bool> needs_n_s(scales, false);
  for (std::size_t s = 0; s < scales; ++s)
    for (std::size_t k = 0; k < K; ++k)
      if (has_frame(k, s) && !carried_by_n0(k, s)) needs_n_s[s] = true;
  bool needs_n0_core = false;
  for (std::size_t k = 0; k < K; ++k)
    needs_n0_core = needs_n0_core || (has_frame(k, scales - 1) && carried_by_n0(k, scales - 1));
  int halo = 0;
  for (std::size_t s = 0; s < scales; ++s)
    if (needs_n_s[s]) halo = std::max(halo, ops::blur_halo(sigmas[s], nu));

  work.result = in.normals ? map::Map(W, H, 4, p) : map::Map();
  work.rotation = in.rotation ? map::Map(W, H, 4, p) : map::Map();
  map::Map& result = work.result;
  map::Map& rotation = work.rotation;
  std::vector<graph::Task> downloads;
  // One band's chain: rows [y0, y1) with the blurs' halo.
  auto add_band = [&](graph::TaskGraph& g, int rows, int b, bool record) {
    const int y0 = b * rows, y1 = std::min(H, y0 + rows);
    const int h0 = std::max(0, y0 - halo), h1 = std::min(H, y1 + halo);
    const map::Rect with_halo{0, h0, W, h1 - h0}, core{0, y0, W, y1 - y0};
    ops::TileChain chain(target, g, "frame band " + std::to_string(b), nu, sc);
    ops::DeviceTile n0, n0_core;
    if (in.frame_form) {
      // N_0 as the blurs take it (ops::supported_normals), made on the device from (n, support).
      const ops::DeviceTile raw = chain.upload(*n4_s, with_halo, 4, W);
      if (record)
        for (auto& t : n4_ready) t.precede(chain.writer(raw));
      n0 = chain.tile(with_halo, 4);
      ops::supported_normals(chain, raw, n0);
      chain.release(raw);
      if (needs_n0_core) {
        n0_core = chain.tile(core, 4);
        chain.copy(n0, core, n0_core);
      }
    }
    ops::DeviceTile region_planes;
    if (!regions.empty()) region_planes = chain.upload_planes(regions, core, 1, W);
    const ops::DeviceTile per_scale = chain.tile(core, 4, int(scales));
    for (std::size_t s = 0; s < scales; ++s) {
      ops::DeviceTile n_s;
      if (needs_n_s[s]) {
        n_s = chain.tile(core, 4);
        ops::blur(chain, n0, n_s, sigmas[s], true);
      }
      const ops::DeviceTile carried = chain.tile(core, 3, int(K));
      for (std::size_t k = 0; k < K; ++k) {
        const ops::DeviceTile l = upload_log(chain, k, s, core);
        if (has_frame(k, s)) {
          const ops::DeviceTile f = upload_frame(chain, k, s, core);
          const ops::DeviceTile one = chain.tile(core, 3);
          ops::frame_carry_log(chain, l, f, carried_by_n0(k, s) ? n0_core : n_s, one);
          chain.copy(one, core, carried, int(k));
          chain.release(one);
          chain.release(f);
        } else {
          chain.copy(l, core, carried, int(k));
        }
        chain.release(l);
      }
      const ops::DeviceTile q = chain.tile(core, 4);
      ops::blend_logs(chain, carried, regions.empty() ? nullptr : &region_planes, in.weights,
                      in.mode, s < in.gains.size() ? in.gains[s] : 1.0f, q);
      chain.copy(q, core, per_scale, int(s));
      chain.release(q);
      chain.release(carried);
      if (needs_n_s[s]) chain.release(n_s);
    }
    const ops::DeviceTile Q = chain.tile(core, 4);
    ops::compose(chain, per_scale, Q);
    const ops::DeviceTile normals = chain.upload(*n4_s, core, 4, W);
    if (record)
      for (auto& t : n4_ready) t.precede(chain.writer(normals));
    const ops::DeviceTile t = chain.upload(*transfer, core, 1, W);
    if (in.rotation) {
      const ops::DeviceTile out = chain.host_tile(rotation, core, 4, W);
      ops::weighted_rotation(chain, normals, Q, &t, out);
      auto done = chain.download(out, rotation, core);
      if (record) downloads.push_back(done);
      chain.release(out);  // its buffer may take the normals' tile
    }
    if (in.normals) {
      const ops::DeviceTile out = chain.host_tile(result, core, 4, W);
      ops::apply(chain, normals, Q, &t, out);
      auto done = chain.download(out, result, core);
      if (record) downloads.push_back(done);
    }
    return chain.device_bytes();
  };
  const long long texels = (long long)sc.tile_size * sc.tile_size;
  auto band_bytes = [&](int rows, int b) {  // a dry build of band b's chain
    graph::TaskGraph scratch;
    return add_band(scratch, rows, b, false);
  };
  const int rows = ops::band_rows_within_budget(
      target, H, int(std::clamp<long long>(texels / std::max(1, W), 1, H)), std::min(16, H),
      band_bytes, "pipeline::transfer_frame()'s details (" + std::to_string(W) + " texels wide)");
  for (int b = 0; b * rows < H; ++b) add_band(graph, rows, b, true);
  return downloads;
}

FrameDetailsMaps frame_details(const ops::Target& target, const FrameDetails& in,
                               const ops::Numerics& nu, const ops::Schedule& sc) {
  if (!in.n4 || in.n4->width() != in.size || in.n4->height() != in.size)
    throw InternalError("pipeline::frame_details(): the deformed target's map is not " +
                        std::to_string(in.size) + " texels a side");
  FrameDetailsWork work;
  graph::TaskGraph g;
  add_frame_details(target, g, in, nu, sc, work, {});
  target.run(g);
  // Moved, not copied (a conditional expression would copy the 268 MB of a 4096 map).
  const auto as_float = [](map::Map& m) {
    if (m.empty() || m.precision() == map::Precision::f32) return std::move(m);
    return m.converted(map::Precision::f32);
  };
  FrameDetailsMaps out;
  out.normal = as_float(work.result);
  out.rotation = as_float(work.rotation);
  return out;
}

}  // namespace furrow::pipeline::detail
