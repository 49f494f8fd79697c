#include "furrow/mesh/bake.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <thread>
#include <unordered_map>

#include "atlas_taps.hpp"
#include "furrow/error.hpp"
#include "texel_raster.hpp"

namespace furrow::mesh {

namespace {
using raster::bilinear;
using raster::for_bands;
using raster::pad;
using raster::rasterize;
using raster::to_texel;

// The mesh's edges with their lengths, per vertex: built once for all the distance fields.
using EdgeGraph = std::vector<std::vector<std::pair<std::uint32_t, double>>>;

EdgeGraph edge_graph(const Mesh& m) {
  EdgeGraph adj(m.positions.size());
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      const double l = length(m.positions[a] - m.positions[b]);
      adj[a].push_back({b, l});
      adj[b].push_back({a, l});
    }
  return adj;
}

// Distances along mesh edges from the vertices marked in `source` (Dijkstra).
std::vector<double> distance_from(const EdgeGraph& adj, const std::vector<std::uint8_t>& source) {
  std::vector<double> d(adj.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (std::uint32_t v = 0; v < source.size(); ++v)
    if (source[v]) d[v] = 0, q.push({0.0, v});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (const auto& [w, l] : adj[v])
      if (dv + l < d[w]) d[w] = dv + l, q.push({d[w], w});
  }
  return d;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// The triangle's UV Jacobian: dP/du and dP/dv for UVs `uv` at its corners.
std::pair<Vec3, Vec3> tangents(const std::array<Vec3, 3>& p, const std::array<Vec2, 3>& uv) {
  const double du1 = uv[1][0] - uv[0][0], du2 = uv[2][0] - uv[0][0];
  const double dv1 = uv[1][1] - uv[0][1], dv2 = uv[2][1] - uv[0][1];
  const double det = du1 * dv2 - du2 * dv1;
  if (std::abs(det) < 1e-300) return {Vec3{0, 0, 0}, Vec3{0, 0, 0}};
  const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  return {(1 / det) * ((dv2 * e1) - (dv1 * e2)), (1 / det) * ((du1 * e2) - (du2 * e1))};
}

}  // namespace

VertexFields vertex_fields(const Correspondence& c, const FaceTemplate& t, double feather_in) {
  const Mesh& m = c.mesh;
  const auto regions = t.regions();
  std::vector<int> patch_region(t.patches.size());
  for (std::size_t p = 0; p < t.patches.size(); ++p)
    patch_region[p] = t.region_id(t.patches[p].region);
  std::vector<std::uint8_t> masked(m.positions.size(), 0);
  std::vector<std::vector<std::uint8_t>> in_region(
      regions.size(), std::vector<std::uint8_t>(m.positions.size(), 0));
  for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
    const int p = ti < c.triangle_patch.size() ? c.triangle_patch[ti] : -1;
    if (p < 0) continue;
    const auto& patch = t.patches[std::size_t(p)];
    const std::size_t r = std::size_t(patch_region[std::size_t(p)]);
    for (auto v : m.triangles[ti]) {
      if (patch.masked) masked[v] = 1;
      in_region[r][v] = 1;
    }
  }
  const double feather = std::max(feather_in, 1e-12);
  const EdgeGraph graph = edge_graph(m);
  VertexFields f;
  f.transfer.assign(m.positions.size(), 1.0f);
  {
    const auto d = distance_from(graph, masked);
    for (std::size_t v = 0; v < d.size(); ++v) f.transfer[v] = float(smoothstep(d[v] / feather));
  }
  auto& weight = f.region_weights;
  weight.assign(regions.size(), std::vector<float>(m.positions.size(), 0.0f));
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const auto d = distance_from(graph, in_region[r]);
    for (std::size_t v = 0; v < d.size(); ++v)
      weight[r][v] = float(1.0 - smoothstep(d[v] / feather));
  }
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    double s = 0;
    for (std::size_t r = 0; r < regions.size(); ++r) s += weight[r][v];
    for (std::size_t r = 0; r < regions.size(); ++r)
      weight[r][v] = s > 0 ? float(weight[r][v] / s) : 0.0f;
  }
  return f;
}

BakedMaps bake(const Correspondence& c, const FaceTemplate& t, const BakeOptions& o,
               const std::string& what) {
  if (o.size < 1 || o.size > 32768)
    throw InputError("mesh::bake(): size " + std::to_string(o.size) + ", expected 1..32768");
  const Mesh& m = c.mesh;
  const bool own = o.space == BakeSpace::own_uvs;
  if ((own || o.displacement || o.normal_map) && !m.has_uvs())
    throw InputError(
        "mesh::bake(): " + what + " has no UVs of its own, which " +
        (own ? std::string("baking in its own layout") : std::string("a displacement map")) +
        " needs");
  const int N = o.size;
  BakedMaps b;
  b.normal = map::Map(N, N, 3);
  b.support = map::Map(N, N, 1);
  b.position = map::Map(N, N, 3);
  const bool weights = o.weights;
  const auto regions = t.regions();
  if (weights) {
    b.transfer = map::Map(N, N, 1);
    b.region_id = map::Map(N, N, 1);
    b.tangent = map::Map(N, N, 3);
    for (std::size_t r = 0; r < regions.size(); ++r) b.region_weights.emplace_back(N, N, 1);
    for (std::size_t i = 0; i < b.region_id.value_count(); ++i) b.region_id.set(i, -1.0f);
  }

  const auto normals =
      c.vertex_normal.size() == m.positions.size() ? c.vertex_normal : vertex_normals(m);
  std::vector<int> patch_region(t.patches.size());
  for (std::size_t p = 0; p < t.patches.size(); ++p)
    patch_region[p] = t.region_id(t.patches[p].region);
  // The transfer and region weights: given (a face's frames share them), else feathered here.
  const bool given = o.fields && o.fields->transfer.size() == m.positions.size() &&
                     o.fields->region_weights.size() == regions.size();
  const VertexFields computed = given || !weights ? VertexFields{} : vertex_fields(c, t, o.feather);
  const VertexFields& fields = given ? *o.fields : computed;
  const std::vector<float>& transfer = fields.transfer;
  const std::vector<std::vector<float>>& weight = fields.region_weights;

  std::vector<std::uint8_t> covered(std::size_t(N) * std::size_t(N), 0);
  std::vector<std::size_t> bake_triangles;
  for (std::size_t ti = 0; ti < m.triangles.size(); ++ti)
    if (own || c.triangle_patch[ti] >= 0) bake_triangles.push_back(ti);
  if (o.on_top && o.on_top->size() == m.triangles.size())
    std::stable_partition(bake_triangles.begin(), bake_triangles.end(),
                          [&](std::size_t ti) { return !(*o.on_top)[ti]; });
  // Own UVs in the tile's square (0-1), where the bake's map and the given maps lie.
  const Vec2 tile_origin = udim_origin(o.tile);
  const auto own_uv_of = [&](std::size_t ti, int k) {
    const Vec2 uv = m.uvs[m.triangle_uvs[ti][std::size_t(k)]];
    return Vec2{uv[0] - tile_origin[0], uv[1] - tile_origin[1]};
  };
  const auto uv_of = [&](std::size_t ti, int k) {
    return own ? own_uv_of(ti, k) : c.atlas_uv[m.triangles[ti][std::size_t(k)]];
  };
  for_bands(N, o.threads, [&](int y0, int y1) {
    for (std::size_t ti : bake_triangles) {
      const Tri& tri = m.triangles[ti];
      std::array<Vec2, 3> uv, px, own_uv;
      std::array<Vec3, 3> p;
      for (int k = 0; k < 3; ++k) {
        uv[std::size_t(k)] = uv_of(ti, k);
        px[std::size_t(k)] = to_texel(uv[std::size_t(k)], N);
        p[std::size_t(k)] = m.positions[tri[std::size_t(k)]];
        if (m.has_uvs()) own_uv[std::size_t(k)] = own_uv_of(ti, k);
      }
      const Vec3 dpdu = tangents(p, uv).first;
      // Plain variables, not a structured binding: the lambda below captures them, which C++17
      // does not allow for bindings (clang refuses it).
      const std::pair<Vec3, Vec3> own_tangents =
          m.has_uvs() ? tangents(p, own_uv) : std::pair<Vec3, Vec3>{};
      const Vec3 own_du = own_tangents.first, own_dv = own_tangents.second;
      const int patch = ti < c.triangle_patch.size() ? c.triangle_patch[ti] : -1;
      const float rid = patch >= 0 ? float(patch_region[std::size_t(patch)]) : -1.0f;
      rasterize(px, N, y0, y1, [&](int x, int y, const std::array<double, 3>& l) {
        Vec3 n =
            normalized(l[0] * normals[tri[0]] + l[1] * normals[tri[1]] + l[2] * normals[tri[2]]);
        const Vec3 pos = l[0] * p[0] + l[1] * p[1] + l[2] * p[2];
        if (o.normal_map) {
          const Vec2 ouv{l[0] * own_uv[0][0] + l[1] * own_uv[1][0] + l[2] * own_uv[2][0],
                         l[0] * own_uv[0][1] + l[1] * own_uv[1][1] + l[2] * own_uv[2][1]};
          const Vec3 nm = normalized({bilinear(*o.normal_map, ouv[0], ouv[1], 0),
                                      bilinear(*o.normal_map, ouv[0], ouv[1], 1),
                                      bilinear(*o.normal_map, ouv[0], ouv[1], 2)});
          if (length(nm) > 0) n = nm;
        } else if (o.displacement) {
          // The displaced surface P + s (d - mid) n: its tangents P_u + s d_u n and P_v + s d_v n.
          const Vec2 ouv{l[0] * own_uv[0][0] + l[1] * own_uv[1][0] + l[2] * own_uv[2][0],
                         l[0] * own_uv[0][1] + l[1] * own_uv[1][1] + l[2] * own_uv[2][1]};
          const double h = 1.0 / o.displacement->width();
          const double du = (bilinear(*o.displacement, ouv[0] + h, ouv[1], 0) -
                             bilinear(*o.displacement, ouv[0] - h, ouv[1], 0)) /
                            (2 * h);
          const double dv = (bilinear(*o.displacement, ouv[0], ouv[1] + h, 0) -
                             bilinear(*o.displacement, ouv[0], ouv[1] - h, 0)) /
                            (2 * h);
          // The tangents in the plane of the smooth normal, so that no displacement gives n
          // itself (the triangle's own plane would facet the map).
          const Vec3 tu = own_du - dot(own_du, n) * n, tv = own_dv - dot(own_dv, n) * n;
          const Vec3 a = tu + (o.displacement_scale * du) * n,
                     bb = tv + (o.displacement_scale * dv) * n;
          Vec3 nd = normalized(cross(a, bb));
          if (dot(nd, n) < 0) nd = -1.0 * nd;  // a mirrored UV layout
          if (length(nd) > 0) n = nd;
        }
        const std::size_t i = std::size_t(y) * std::size_t(N) + std::size_t(x);
        covered[i] = 1;
        for (int k = 0; k < 3; ++k) {
          b.normal.set(x, y, k, float(n[std::size_t(k)]));
          b.position.set(x, y, k, float(pos[std::size_t(k)]));
        }
        b.support.set(x, y, 0, 1.0f);
        if (!weights) return;
        for (int k = 0; k < 3; ++k) b.tangent.set(x, y, k, float(dpdu[std::size_t(k)]));
        b.transfer.set(
            x, y, 0,
            float(l[0] * transfer[tri[0]] + l[1] * transfer[tri[1]] + l[2] * transfer[tri[2]]));
        b.region_id.set(x, y, 0, rid);
        for (std::size_t r = 0; r < regions.size(); ++r)
          b.region_weights[r].set(x, y, 0,
                                  float(l[0] * weight[r][tri[0]] + l[1] * weight[r][tri[1]] +
                                        l[2] * weight[r][tri[2]]));
      });
    }
  });
  b.covered = std::size_t(std::count(covered.begin(), covered.end(), std::uint8_t(1)));
  std::vector<map::Map*> grow{&b.normal, &b.position};
  if (weights) grow.insert(grow.end(), {&b.tangent, &b.transfer});
  for (auto& w : b.region_weights) grow.push_back(&w);
  pad(grow, covered, N, o.padding, &b.normal);
  return b;
}

map::Map normal_and_support(const map::Map& normal, const map::Map& support) {
  map::Map out(normal.width(), normal.height(), 4);
  for (std::size_t i = 0; i < out.texel_count(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) out.set(i * 4 + k, normal.get(i * 3 + k));
    out.set(i * 4 + 3, support.get(i));
  }
  return out;
}

map::Map BakedMaps::normal_and_support() const {
  return mesh::normal_and_support(normal, support);
}

BakedMaps bake_own_uvs(const Mesh& mesh, const FaceTemplate& t, BakeOptions o,
                       const std::string& what) {
  Correspondence whole;
  whole.mesh = mesh;
  whole.input_vertices = mesh.positions.size();
  whole.triangle_patch.assign(mesh.triangles.size(), -1);
  o.space = BakeSpace::own_uvs;
  return bake(whole, t, o, what);
}

std::vector<std::uint8_t> skin_triangles(const Mesh& mesh, const Correspondence& c) {
  const auto piece = connected_pieces(mesh);
  std::unordered_map<std::uint32_t, std::size_t> votes;
  for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
    if (c.triangle_patch[ti] < 0 || ti >= c.input_triangle.size() || c.input_triangle[ti] < 0)
      continue;
    const auto it = std::size_t(c.input_triangle[ti]);
    if (it < mesh.triangles.size()) ++votes[piece[mesh.triangles[it][0]]];
  }
  std::uint32_t skin = 0;
  std::size_t most = 0;
  for (const auto& [p, n] : votes)
    if (n > most) most = n, skin = p;
  std::vector<std::uint8_t> out(mesh.triangles.size(), 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    out[t] = most > 0 && piece[mesh.triangles[t][0]] == skin;
  return out;
}

map::Map resample_to_own_uvs(const Correspondence& c, const map::Map& atlas_map, int size,
                             int padding, const std::string& what, int tile) {
  const Mesh& m = c.mesh;
  if (!m.has_uvs())
    throw InputError("mesh::resample_to_own_uvs(): " + what +
                     " has no UVs of its own to resample into");
  const int W = atlas_map.width(), H = atlas_map.height(), C = atlas_map.channels();
  map::Map out(size, size, C);
  std::vector<std::uint8_t> covered(std::size_t(size) * std::size_t(size), 0);
  const raster::AtlasSurface surface(c, W, H);
  // raster::bilinear, with taps from elsewhere on the face left out (atlas_taps.hpp).
  raster::for_own_texel_taps(surface, size, tile, [&](int x, int y, const raster::Taps& t) {
    for (int ch = 0; ch < C; ++ch) {
      const auto a = [&](int j) {
        return atlas_map.get(std::size_t(t.tap[std::size_t(j)]) * C + ch);
      };
      out.set(x, y, ch,
              float((1 - t.fy) * ((1 - t.fx) * a(0) + t.fx * a(1)) +
                    t.fy * ((1 - t.fx) * a(2) + t.fx * a(3))));
    }
    covered[std::size_t(y) * std::size_t(size) + std::size_t(x)] = 1;
  });
  pad({&out}, covered, size, padding, nullptr);
  return out;
}

}  // namespace furrow::mesh
