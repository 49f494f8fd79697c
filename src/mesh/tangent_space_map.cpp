#include "furrow/mesh/tangent_space_map.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"
#include "texel_raster.hpp"

namespace furrow::mesh {
namespace {

// The interpolated frame at barycentric l: T and N as a renderer's rasterizer hands them to
// the pixel shader (interpolated, not renormalized), B = sign * cross(N, T).
struct Frame {
  Vec3 t, b, n;
};

// `unit(i)`: the mesh's normal i normalized; the maps normalize them once per map rather than
// per texel and corner (the same values: normalized() of the same vector).
template <class UnitNormal>
Frame frame_at(const Mesh& m, const UnitNormal& unit, const std::vector<Tangent>& tangents,
               std::size_t tri, const std::array<double, 3>& l) {
  Vec3 t{0, 0, 0}, n{0, 0, 0};
  double sign = 0;
  for (int c = 0; c < 3; ++c) {
    const Tangent& tg = tangents[3 * tri + std::size_t(c)];
    const double w = l[std::size_t(c)];
    t = t + w * Vec3{tg[0], tg[1], tg[2]};
    n = n + w * unit(m.triangle_normals[tri][std::size_t(c)]);
    sign += w * tg[3];
  }
  const Vec3 b = (sign < 0 ? -1.0 : 1.0) * cross(n, t);
  return {t, b, n};
}

std::vector<Vec3> unit_normals(const Mesh& m) {
  std::vector<Vec3> out(m.normals.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = normalized(m.normals[i]);
  return out;
}

// The tangent-space value whose decoding under frame f gives `target`: the exact inverse of
// the decoding (M ts = target up to scale, then unit length). Closed-form 3 x 3 inverse: the
// frame is never near singular on a sane mesh (T and B are perpendicular to N); a degenerate
// one leaves the texel straight up.
Eigen::Vector3d encode(const Frame& f, const Eigen::Vector3d& target, GreenAxis green) {
  Eigen::Matrix3d M;
  M << f.t[0], f.b[0], f.n[0], f.t[1], f.b[1], f.n[1], f.t[2], f.b[2], f.n[2];
  const double det = M.determinant();
  Eigen::Vector3d ts =
      std::abs(det) > 1e-12 ? Eigen::Vector3d(M.inverse() * target) : Eigen::Vector3d(0, 0, 1);
  if (!ts.allFinite() || ts.norm() == 0) ts = Eigen::Vector3d(0, 0, 1);
  ts.normalize();
  if (green == GreenAxis::y_down) ts.y() = -ts.y();
  return ts;
}

void require_map_inputs(const Mesh& m, const std::vector<Tangent>& tangents,
                        const map::Map& object_normals, const std::string& what) {
  if (!m.has_uvs() || !m.has_normals())
    throw InputError("mesh::tangent_space_map(): " + what + " has no UVs or no normals");
  if (tangents.size() != 3 * m.triangles.size())
    throw InternalError("mesh::tangent_space_map(): one tangent per corner expected");
  if (object_normals.channels() < 3 || object_normals.width() != object_normals.height())
    throw InputError("mesh::tangent_space_map(): the object-space map of " + what +
                     " must be square with 3 or more channels");
}

// The map's background: straight up.
map::Map straight_up(int size) {
  map::Map out(size, size, 4);
  for (std::size_t i = 0; i < out.texel_count(); ++i) out.set(4 * i + 2, 1.0f);
  return out;
}

}  // namespace

GreenAxis parse_green_axis(const std::string& text) {
  // y+ is OpenGL's, Blender's and glTF's convention, y- DirectX's and Unreal's.
  static constexpr auto k_names = name_table<GreenAxis>("green axis",
                                                        {{GreenAxis::y_up, "y+"},
                                                         {GreenAxis::y_down, "y-"},
                                                         {GreenAxis::y_up, "opengl"},
                                                         {GreenAxis::y_down, "directx"}},
                                                        NameCase::ignore);
  return k_names.parse<InputError>(text, "mesh::parse_green_axis()");
}

Vec3 decode_tangent_space(const Mesh& m, const std::vector<Tangent>& tangents, std::size_t tri,
                          const std::array<double, 3>& l, const Vec3& ts, GreenAxis green) {
  const Frame f = frame_at(
      m, [&](std::size_t v) { return normalized(m.normals[v]); }, tangents, tri, l);
  const double y = green == GreenAxis::y_down ? -ts[1] : ts[1];
  return normalized(ts[0] * f.t + y * f.b + ts[2] * f.n);
}

map::Map tangent_space_map(const Mesh& m, const std::vector<Tangent>& tangents,
                           const map::Map& object_normals, GreenAxis green, int padding,
                           const std::string& what, const std::vector<std::uint8_t>* on_top,
                           int tile) {
  require_map_inputs(m, tangents, object_normals, what);
  const int size = object_normals.width();
  const std::vector<Vec3> unit_of = unit_normals(m);
  const auto unit = [&](std::size_t v) { return unit_of[v]; };
  map::Map out = straight_up(size);
  std::vector<std::uint8_t> covered(std::size_t(size) * std::size_t(size), 0);
  std::vector<std::size_t> order(m.triangles.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = t;
  if (on_top && on_top->size() == order.size())
    std::stable_partition(order.begin(), order.end(), [&](std::size_t t) { return !(*on_top)[t]; });
  raster::for_bands(size, 0, [&](int y0, int y1) {
    for (std::size_t ti : order) {
      std::array<Vec2, 3> px;
      for (int k = 0; k < 3; ++k)
        px[std::size_t(k)] =
            raster::to_tile_texel(m.uvs[m.triangle_uvs[ti][std::size_t(k)]], tile, size);
      raster::rasterize(px, size, y0, y1, [&](int x, int y, const std::array<double, 3>& l) {
        const Eigen::Vector3d target(object_normals.get(x, y, 0), object_normals.get(x, y, 1),
                                     object_normals.get(x, y, 2));
        const Eigen::Vector3d ts = encode(frame_at(m, unit, tangents, ti, l), target, green);
        out.set(x, y, 0, float(ts.x()));
        out.set(x, y, 1, float(ts.y()));
        out.set(x, y, 2, float(ts.z()));
        out.set(x, y, 3, 1.0f);
        covered[std::size_t(y) * std::size_t(size) + std::size_t(x)] = 1;
      });
    }
  });
  raster::pad({&out}, covered, size, padding, &out);
  return out;
}

map::Map tangent_space_map(const Mesh& m, const std::vector<Tangent>& tangents,
                           const map::Map& object_normals, GreenAxis green,
                           const TexelBinding& binding, const std::string& what) {
  require_map_inputs(m, tangents, object_normals, what);
  const int size = object_normals.width();
  if (binding.size != size)
    throw InternalError("mesh::tangent_space_map(): a binding of " + std::to_string(binding.size) +
                        " texels for a map of " + std::to_string(size));
  const std::vector<Vec3> unit_of = unit_normals(m);
  const auto unit = [&](std::size_t v) { return unit_of[v]; };
  map::Map out = straight_up(size);
  const int n = int(binding.texel.size());
  raster::for_bands(n, 0, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      const std::size_t i = binding.texel[std::size_t(k)];
      const auto& w = binding.weight[std::size_t(k)];
      const std::array<double, 3> l{w[0], w[1], w[2]};
      const Eigen::Vector3d target(
          object_normals.get(i * std::size_t(object_normals.channels())),
          object_normals.get(i * std::size_t(object_normals.channels()) + 1),
          object_normals.get(i * std::size_t(object_normals.channels()) + 2));
      const Eigen::Vector3d ts =
          encode(frame_at(m, unit, tangents, binding.triangle[std::size_t(k)], l), target, green);
      for (std::size_t c = 0; c < 3; ++c) out.set(4 * i + c, float(ts[Eigen::Index(c)]));
      out.set(4 * i + 3, 1.0f);
    }
  });
  raster::apply_padding(binding.pad, out, true);
  return out;
}

}  // namespace furrow::mesh
