#include "furrow/pipeline/frame_output.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/name_table.hpp"
#include "furrow/pipeline/gather_views.hpp"
#include "furrow/pipeline/preview.hpp"

namespace furrow::pipeline {

mesh::Mesh deformed_mesh(const mesh::Mesh& target, const std::vector<mesh::Vec3>& positions) {
  mesh::Mesh m = target;
  m.positions = positions;
  // Smooth normals per vertex, written with the mesh, so that a renderer shades with the very
  // normals the tangent-space map was made for.
  m.normals = mesh::vertex_normals(m);
  m.triangle_normals = m.triangles;
  return m;
}

std::vector<mesh::Tangent> bind_pose_tangents(const mesh::Mesh& target) {
  return mesh::mikktspace_tangents(deformed_mesh(target, target.positions));
}

namespace {
constexpr auto k_tangent_basis_names = name_table<TangentBasis>(
    "tangent basis", {{TangentBasis::frame, "frame"}, {TangentBasis::bind_pose, "bind-pose"}});
}  // namespace

map::ExrCompression frame_compression(const std::string& text) {
  map::ExrCompression c;
  try {
    c = map::parse_exr_compression(text);
  } catch (const Error& e) {
    throw InputError(e.what());
  }
  if (!map::is_lossless(c) && c != map::ExrCompression::pxr24)
    throw InputError("EXR compression '" + text +
                     "' is lossy, expected one exact on the maps' half values: none, rle, zips, "
                     "zip, piz or pxr24");
  return c;
}

TangentBasis parse_tangent_basis(const std::string& text) {
  return k_tangent_basis_names.parse<InputError>(text, "pipeline::parse_tangent_basis()");
}

const char* tangent_basis_name(TangentBasis basis) {
  return k_tangent_basis_names.name(basis);
}

std::string frame_file_stem(const std::string& stem, int frame) {
  if (frame == k_still) return stem;
  char buf[32];
  // The magnitude as a long long: -INT_MIN + 1 and its neighbours stay exact.
  const long long magnitude = frame < 0 ? -static_cast<long long>(frame) : frame;
  std::snprintf(buf, sizeof buf, "%s%04lld", frame < 0 ? "-" : "", magnitude);
  return stem + "." + buf;
}

std::vector<std::string> write_frame(const std::string& dir, int frame, const mesh::Mesh& target,
                                     const TransferResult& r, const FrameOutputOptions& o,
                                     const std::vector<std::uint8_t>* skin) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    throw OutputError("pipeline::write_frame(): cannot create the folder '" + dir + "'");
  const auto name = [&](const char* stem, const char* ext) {
    return (std::filesystem::path(dir) / (frame_file_stem(stem, frame) + "." + ext)).string();
  };
  // Each step in the trace when the caller keeps one.
  const auto step = [&](const char* what, const auto& f) {
    if (!o.trace) return f();
    return graph::in_span(*o.trace, what, graph::HostSpan::Kind::work, f);
  };
  // The steps and what each waits for (indices of earlier steps): run at once on the
  // executor's host workers where one is given, else in this order.
  struct Step {
    const char* name;
    std::function<void()> run;
    std::vector<std::size_t> after;
  };
  std::vector<Step> steps;
  std::vector<std::string> written;
  mesh::Mesh m;
  steps.push_back({"the frame's mesh", [&] { m = deformed_mesh(target, r.deformed); }, {}});
  const std::size_t mesh_step = 0;
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  w.compression = o.compression;
  w.attributes = o.attributes;
  std::vector<mesh::Tangent> own;
  // The own-UV maps by UDIM tile: 1001's, then the target's other tiles'. A target in one tile
  // gets normal.NNNN.exr; one over several, normal.TILE.NNNN.exr for every tile (1001 too), the
  // names a renderer's <UDIM> token reads.
  struct TileMaps {
    int tile;
    const map::Map* normal;
    const mesh::TexelBinding* bound;
    map::Map ts;
  };
  std::vector<TileMaps> tiles;
  if (!r.normal_own.empty()) {
    if (r.first_tile || !r.udim)
      tiles.push_back(
          {mesh::k_first_udim, &r.normal_own, r.binding ? &r.binding->own : nullptr, {}});
    for (const auto& t : r.other_tiles) {
      const mesh::TexelBinding* bound = nullptr;
      if (r.binding)
        for (const auto& b : r.binding->other_tiles)
          if (b.tile == t.tile) bound = &b.own;
      tiles.push_back({t.tile, &t.normal, bound, {}});
    }
  }
  const bool tiled = r.udim;
  const auto tile_name = [&](const char* stem, int tile, const char* ext) {
    const std::string s = tiled ? std::string(stem) + "." + std::to_string(tile) : stem;
    return (std::filesystem::path(dir) / (frame_file_stem(s, frame) + "." + ext)).string();
  };
  const bool tangent_space = !tiles.empty() && o.tangent_space && target.has_uvs();
  const bool bind = o.tangents == TangentBasis::bind_pose;
  std::vector<std::size_t> ts_after{mesh_step};
  if (tangent_space) {
    if (!bind)
      steps.push_back(
          {"the frame's tangents", [&] { own = mesh::mikktspace_tangents(m); }, {mesh_step}});
    else if (!o.bind_pose_tangents)
      steps.push_back({"the bind pose's tangents", [&] { own = bind_pose_tangents(target); }, {}});
    if (!bind || !o.bind_pose_tangents) ts_after.push_back(steps.size() - 1);
  }
  for (TileMaps& t : tiles) {
    auto wo = w;
    wo.attributes["furrow.space"] = "object space";
    if (tiled) wo.attributes["furrow.udim"] = std::to_string(t.tile);
    written.push_back(tile_name("normal", t.tile, "exr"));
    steps.push_back({"write normal.exr",
                     [&, wo, path = written.back()] { map::write_exr(path, *t.normal, wo); },
                     {}});
    if (tangent_space) {
      auto wt = w;
      wt.attributes["furrow.space"] =
          std::string("tangent space, MikkTSpace ") +
          (bind ? "of the bind pose" : "of this frame's mesh") + ", " +
          (o.green == mesh::GreenAxis::y_up ? "Y+ (OpenGL)" : "Y- (DirectX)") +
          ", for the mesh's own normals";
      wt.attributes["furrow.tangents"] = tangent_basis_name(o.tangents);
      if (tiled) wt.attributes["furrow.udim"] = std::to_string(t.tile);
      // Through the frame's own-UV binding where it is the one this map needs (its size and
      // padding, the skin on top), else rasterized.
      const bool use_binding =
          t.bound && skin && t.bound->size == t.normal->width() && t.bound->padding == o.padding;
      steps.push_back(
          {"the tangent-space map",
           [&, use_binding] {
             const auto& tangents = bind && o.bind_pose_tangents ? *o.bind_pose_tangents : own;
             if (!use_binding) {
               t.ts = mesh::tangent_space_map(m, tangents, *t.normal, o.green, o.padding,
                                              "the deformed target", skin, t.tile);
               return;
             }
             // On the device; on the host where the whole maps exceed its memory
             // budget.
             if (o.device) try {
                 t.ts =
                     device_tangent_space_map(*o.device, m, tangents, *t.normal, o.green, *t.bound);
                 return;
               } catch (const graph::BudgetError&) {
               }
             t.ts = mesh::tangent_space_map(m, tangents, *t.normal, o.green, *t.bound,
                                            "the deformed target");
           },
           ts_after});
      const std::size_t ts_step = steps.size() - 1;
      written.push_back(tile_name("normal_ts", t.tile, "exr"));
      steps.push_back({"write normal_ts.exr",
                       [&, wt, path = written.back()] { map::write_exr(path, t.ts, wt); },
                       {ts_step}});
      if (o.previews) {
        written.push_back(tile_name("normal_ts", t.tile, "png"));
        steps.push_back(
            {"write normal_ts.png",
             [&, path = written.back()] { map::write_png(path, t.ts, 8, map::Encoding::normal); },
             {ts_step}});
      }
    }
    if (o.previews) {
      written.push_back(tile_name("shaded", t.tile, "png"));
      steps.push_back({"write shaded.png",
                       [&, path = written.back()] {
                         map::write_png(path, shade_normals(*t.normal), 8, map::Encoding::value);
                       },
                       {}});
    }
  }
  written.push_back(name("mesh", "obj"));
  steps.push_back(
      {"write mesh.obj",
       [&, path = written.back()] { mesh::write_obj(path, m, "furrow: the deformed target"); },
       {mesh_step}});
  if (!o.executor) {
    for (const auto& st : steps) step(st.name, st.run);
  } else {
    // Each step a host task (traced as one by the executor). A frame's writing, once begun,
    // is not cancelled half-way: an interrupted take keeps whole frames.
    graph::TaskGraph g;
    g.set_cancellable(false);
    std::vector<graph::Task> tasks;
    for (const auto& st : steps) {
      tasks.push_back(g.host(st.name, st.run));
      for (std::size_t a : st.after) tasks[a].precede(tasks.back());
    }
    o.executor->run(g).wait();
  }
  return written;
}

}  // namespace furrow::pipeline
