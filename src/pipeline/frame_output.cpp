#include "furrow/pipeline/frame_output.hpp"

#include <cstdio>
#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/name_table.hpp"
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

TangentBasis parse_tangent_basis(const std::string& text) {
  return k_tangent_basis_names.parse<InputError>(text, "pipeline::parse_tangent_basis()");
}

const char* tangent_basis_name(TangentBasis basis) {
  return k_tangent_basis_names.name(basis);
}

std::vector<std::string> write_frame(const std::string& dir, int frame, const mesh::Mesh& target,
                                     const TransferResult& r, const FrameOutputOptions& o,
                                     const std::vector<std::uint8_t>* skin) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    throw OutputError("pipeline::write_frame(): cannot create the folder '" + dir + "'");
  const auto name = [&](const char* stem, const char* ext) {
    char buf[64];
    if (frame >= 0)
      std::snprintf(buf, sizeof buf, "%s.%04d.%s", stem, frame, ext);
    else
      std::snprintf(buf, sizeof buf, "%s.%s", stem, ext);
    return (std::filesystem::path(dir) / buf).string();
  };
  // Each step in the trace when the caller keeps one.
  const auto step = [&](const char* what, const auto& f) {
    if (!o.trace) return f();
    return graph::in_span(*o.trace, what, graph::HostSpan::Kind::work, f);
  };
  std::vector<std::string> written;
  const mesh::Mesh m = step("the frame's mesh", [&] { return deformed_mesh(target, r.deformed); });
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  w.attributes = o.attributes;
  if (!r.normal_own.empty()) {
    auto wo = w;
    wo.attributes["furrow.space"] = "object space";
    written.push_back(name("normal", "exr"));
    step("write normal.exr", [&] { map::write_exr(written.back(), r.normal_own, wo); });
    if (o.tangent_space && m.has_uvs()) {
      const bool bind = o.tangents == TangentBasis::bind_pose;
      std::vector<mesh::Tangent> own;
      if (!bind)
        own = step("the frame's tangents", [&] { return mesh::mikktspace_tangents(m); });
      else if (!o.bind_pose_tangents)
        own = step("the bind pose's tangents", [&] { return bind_pose_tangents(target); });
      const auto& tangents = bind && o.bind_pose_tangents ? *o.bind_pose_tangents : own;
      auto wt = w;
      wt.attributes["furrow.space"] =
          std::string("tangent space, MikkTSpace ") +
          (bind ? "of the bind pose" : "of this frame's mesh") + ", " +
          (o.green == mesh::GreenAxis::y_up ? "Y+ (OpenGL)" : "Y- (DirectX)") +
          ", for the mesh's own normals";
      wt.attributes["furrow.tangents"] = tangent_basis_name(o.tangents);
      // Through the frame's own-UV binding where it is the one this map needs (its size and
      // padding, the skin on top), else rasterized.
      const mesh::TexelBinding* bound = r.binding ? &r.binding->own : nullptr;
      const bool use_binding =
          bound && skin && bound->size == r.normal_own.width() && bound->padding == o.padding;
      const map::Map ts = step("the tangent-space map", [&] {
        return use_binding ? mesh::tangent_space_map(m, tangents, r.normal_own, o.green, *bound,
                                                     "the deformed target")
                           : mesh::tangent_space_map(m, tangents, r.normal_own, o.green, o.padding,
                                                     "the deformed target", skin);
      });
      written.push_back(name("normal_ts", "exr"));
      step("write normal_ts.exr", [&] { map::write_exr(written.back(), ts, wt); });
      if (o.previews) {
        written.push_back(name("normal_ts", "png"));
        map::write_png(written.back(), ts, 8, map::Encoding::normal);
      }
    }
    if (o.previews) {
      written.push_back(name("shaded", "png"));
      map::write_png(written.back(), shade_normals(r.normal_own), 8, map::Encoding::value);
    }
  }
  written.push_back(name("mesh", "obj"));
  step("write mesh.obj",
       [&] { mesh::write_obj(written.back(), m, "furrow: the deformed target"); });
  return written;
}

}  // namespace furrow::pipeline
