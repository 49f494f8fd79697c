#include "furrow/pipeline/frame_output.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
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

void check_frame_zip_level(int level, map::ExrCompression compression) {
  if (level < 0 || level > 9)
    throw InputError("zip level " + std::to_string(level) +
                     ", expected 1 (fastest) to 9 (smallest)");
  if (level != 0 && compression != map::ExrCompression::zip &&
      compression != map::ExrCompression::zips)
    throw InputError("zip level " + std::to_string(level) +
                     " is for the zip and zips codecs, not " + map::to_string(compression));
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

namespace {

// A result's own-UV maps by UDIM tile, as written: 1001's, then the target's other tiles'. A
// target in one tile gets normal.NNNN.exr; one over several, normal.TILE.NNNN.exr for every tile
// (1001 too), the names a renderer's <UDIM> token reads.
struct OwnTileRef {
  int tile;
  map::Map* normal;
  const mesh::TexelBinding* bound;
};
std::vector<OwnTileRef> own_tiles(TransferResult& r) {
  std::vector<OwnTileRef> tiles;
  if (r.normal_own.empty()) return tiles;
  if (r.first_tile || !r.udim)
    tiles.push_back({mesh::k_first_udim, &r.normal_own, r.binding ? &r.binding->own : nullptr});
  for (auto& t : r.other_tiles) {
    const mesh::TexelBinding* bound = nullptr;
    if (r.binding)
      for (const auto& b : r.binding->other_tiles)
        if (b.tile == t.tile) bound = &b.own;
    tiles.push_back({t.tile, &t.normal, bound});
  }
  return tiles;
}

// The tangent-space map of one tile: through the frame's own-UV binding where it is the one
// this map needs (its size and padding, the skin on top), on the device where one is given (on
// the host where the whole maps exceed its memory budget); else rasterized.
map::Map tangent_space_tile(const mesh::Mesh& m, const std::vector<mesh::Tangent>& tangents,
                            const OwnTileRef& t, const FrameOutputOptions& o,
                            const std::vector<std::uint8_t>* skin) {
  const bool use_binding =
      t.bound && skin && t.bound->size == t.normal->width() && t.bound->padding == o.padding;
  if (!use_binding)
    return mesh::tangent_space_map(m, tangents, *t.normal, o.green, o.padding,
                                   "the deformed target", skin, t.tile);
  if (o.device) try {
      return device_tangent_space_map(*o.device, m, tangents, *t.normal, o.green, *t.bound);
    } catch (const graph::BudgetError&) {
    }
  return mesh::tangent_space_map(m, tangents, *t.normal, o.green, *t.bound, "the deformed target");
}

}  // namespace

map::Map at_file_precision(map::Map& m, const FrameOutputOptions& o) {
  if (o.previews) return std::move(m);
  map::Map h = m.converted(map::Precision::f16);
  m = map::Map();
  return h;
}

PreparedFrame prepare_frame(const mesh::Mesh& target, TransferResult& r,
                            const FrameOutputOptions& o, const std::vector<std::uint8_t>* skin,
                            mesh::Mesh mesh, std::vector<mesh::Tangent> tangents) {
  const auto step = [&](const char* what, const auto& f) {
    if (!o.trace) return f();
    return graph::in_span(*o.trace, what, graph::HostSpan::Kind::work, f);
  };
  PreparedFrame f;
  f.tiled = r.udim;
  if (mesh.positions.empty())
    mesh = step("the frame's mesh", [&] { return deformed_mesh(target, r.deformed); });
  const std::vector<OwnTileRef> tiles = own_tiles(r);
  const bool tangent_space = !tiles.empty() && o.tangent_space && target.has_uvs();
  const bool bind = o.tangents == TangentBasis::bind_pose;
  if (tangent_space && tangents.empty() && !(bind && o.bind_pose_tangents))
    tangents = bind ? step("the bind pose's tangents", [&] { return bind_pose_tangents(target); })
                    : step("the frame's tangents", [&] { return mesh::mikktspace_tangents(mesh); });
  const auto& use = bind && o.bind_pose_tangents ? *o.bind_pose_tangents : tangents;
  for (const OwnTileRef& t : tiles) {
    PreparedFrame::Tile pt;
    pt.tile = t.tile;
    if (tangent_space)
      pt.tangent_space =
          step("the tangent-space map", [&] { return tangent_space_tile(mesh, use, t, o, skin); });
    // The object-space map first: the float tangent-space map goes right after it.
    pt.normal = step("to the files' precision", [&] { return at_file_precision(*t.normal, o); });
    if (tangent_space)
      pt.tangent_space =
          step("to the files' precision", [&] { return at_file_precision(pt.tangent_space, o); });
    f.tiles.push_back(std::move(pt));
  }
  if (!target.has_uvs() && !r.normal_atlas.empty())
    f.atlas_normal =
        step("to the files' precision", [&] { return at_file_precision(r.normal_atlas, o); });
  f.mesh = std::move(mesh);
  return f;
}

std::vector<std::string> write_prepared_frame(const std::string& dir, int frame,
                                              const PreparedFrame& f, const FrameOutputOptions& o) {
  map::make_output_folder(dir, "pipeline::write_frame()");
  const auto name = [&](const char* stem, const char* ext) {
    return (std::filesystem::path(dir) / (frame_file_stem(stem, frame) + "." + ext)).string();
  };
  const auto tile_name = [&](const char* stem, int tile, const char* ext) {
    const std::string s = f.tiled ? std::string(stem) + "." + std::to_string(tile) : stem;
    return (std::filesystem::path(dir) / (frame_file_stem(s, frame) + "." + ext)).string();
  };
  // The steps, independent of each other: run at once on the executor's host workers where
  // one is given, else in this order.
  struct Step {
    const char* name;
    std::function<void()> run;
  };
  std::vector<Step> steps;
  std::vector<std::string> written;
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  w.compression = o.compression;
  w.zip_level = o.zip_level;
  w.attributes = o.attributes;
  const bool bind = o.tangents == TangentBasis::bind_pose;
  for (const PreparedFrame::Tile& t : f.tiles) {
    auto wo = w;
    wo.attributes["furrow.space"] = "object space";
    if (f.tiled) wo.attributes["furrow.udim"] = std::to_string(t.tile);
    written.push_back(tile_name("normal", t.tile, "exr"));
    steps.push_back({"write normal.exr",
                     [&, wo, path = written.back()] { map::write_exr(path, t.normal, wo); }});
    if (!t.tangent_space.empty()) {
      auto wt = w;
      wt.attributes["furrow.space"] =
          std::string("tangent space, MikkTSpace ") +
          (bind ? "of the bind pose" : "of this frame's mesh") + ", " +
          (o.green == mesh::GreenAxis::y_up ? "Y+ (OpenGL)" : "Y- (DirectX)") +
          ", for the mesh's own normals";
      wt.attributes["furrow.tangents"] = tangent_basis_name(o.tangents);
      if (f.tiled) wt.attributes["furrow.udim"] = std::to_string(t.tile);
      written.push_back(tile_name("normal_ts", t.tile, "exr"));
      steps.push_back({"write normal_ts.exr", [&, wt, path = written.back()] {
                         map::write_exr(path, t.tangent_space, wt);
                       }});
      if (o.previews) {
        written.push_back(tile_name("normal_ts", t.tile, "png"));
        steps.push_back({"write normal_ts.png", [&, path = written.back()] {
                           map::write_png(path, t.tangent_space, 8, map::Encoding::normal);
                         }});
      }
    }
    if (o.previews) {
      written.push_back(tile_name("shaded", t.tile, "png"));
      steps.push_back({"write shaded.png", [&, path = written.back()] {
                         map::write_png(path, shade_normals(t.normal), 8, map::Encoding::value);
                       }});
    }
  }
  if (!f.atlas_normal.empty()) {
    auto wa = w;
    wa.attributes["furrow.space"] = "object space, furrow's atlas layout (the target has no UVs)";
    written.push_back(name("normal_atlas", "exr"));
    steps.push_back({"write normal_atlas.exr",
                     [&, wa, path = written.back()] { map::write_exr(path, f.atlas_normal, wa); }});
    if (o.previews) {
      written.push_back(name("shaded_atlas", "png"));
      steps.push_back({"write shaded_atlas.png", [&, path = written.back()] {
                         map::write_png(path, shade_normals(f.atlas_normal), 8,
                                        map::Encoding::value);
                       }});
    }
  }
  written.push_back(name("mesh", "obj"));
  steps.push_back({"write mesh.obj", [&, path = written.back()] {
                     mesh::write_obj(path, f.mesh, "furrow: the deformed target");
                   }});
  if (!o.executor) {
    for (const auto& st : steps) {
      if (o.trace)
        graph::in_span(*o.trace, st.name, graph::HostSpan::Kind::work, st.run);
      else
        st.run();
    }
  } else {
    // Each step a host task (traced as one by the executor). A frame's writing, once begun,
    // is not cancelled half-way: an interrupted take keeps whole frames.
    graph::TaskGraph g;
    g.set_cancellable(false);
    for (const auto& st : steps) g.host(st.name, st.run);
    o.executor->run(g).wait();
  }
  return written;
}

std::vector<std::string> write_frame(const std::string& dir, int frame, const mesh::Mesh& target,
                                     const TransferResult& r, const FrameOutputOptions& o,
                                     const std::vector<std::uint8_t>* skin) {
  // The maps the files need, copied: the caller keeps its result.
  TransferResult own;
  own.deformed = r.deformed;
  own.normal_own = r.normal_own;
  own.other_tiles.reserve(r.other_tiles.size());
  for (const auto& t : r.other_tiles) own.other_tiles.push_back({t.tile, t.normal, {}});
  own.udim = r.udim;
  own.first_tile = r.first_tile;
  own.binding = r.binding;
  if (!target.has_uvs()) own.normal_atlas = r.normal_atlas;
  const PreparedFrame f = prepare_frame(target, own, o, skin);
  return write_prepared_frame(dir, frame, f, o);
}

}  // namespace furrow::pipeline
