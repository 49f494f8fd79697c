#include <doctest/doctest.h>

#include <cmath>

#include "furrow/error.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;
using mesh::operator-;

namespace {

// Smooth per-vertex normals as per-corner normals (what furrow writes with a deformed mesh).
void give_vertex_normals(mesh::Mesh& m) {
  m.normals = mesh::vertex_normals(m);
  m.triangle_normals = m.triangles;
}

// An object-space normal field over UV, tilted differently everywhere.
mesh::Vec3 field(double u, double v) {
  return mesh::normalized({0.4 * std::sin(5 * u), 0.3 * std::cos(4 * v), 1.0});
}

map::Map field_map(int size, const mesh::Mesh& m, bool around_normals) {
  map::Map out(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = 1 - (y + 0.5) / size;
      mesh::Vec3 n = field(u, v);
      if (around_normals) n = mesh::normalized({n[0], n[1], -n[2]});  // faces -z: mirrored
      for (int c = 0; c < 3; ++c) out.set(x, y, c, float(n[std::size_t(c)]));
    }
  (void)m;
  return out;
}

// The texel centres inside triangle t, with their barycentrics.
template <class Fn>
void texels_of(const mesh::Mesh& m, std::size_t t, int size, Fn&& fn) {
  std::array<mesh::Vec2, 3> p;
  for (int k = 0; k < 3; ++k) {
    const auto& uv = m.uvs[m.triangle_uvs[t][std::size_t(k)]];
    p[std::size_t(k)] = {uv[0] * size, (1 - uv[1]) * size};
  }
  const double den =
      (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double l1 =
          ((px - p[0][0]) * (p[2][1] - p[0][1]) - (py - p[0][1]) * (p[2][0] - p[0][0])) / den;
      const double l2 =
          ((p[1][0] - p[0][0]) * (py - p[0][1]) - (p[1][1] - p[0][1]) * (px - p[0][0])) / den;
      const double l0 = 1 - l1 - l2;
      if (l0 > 1e-6 && l1 > 1e-6 && l2 > 1e-6) fn(x, y, std::array<double, 3>{l0, l1, l2});
    }
}

}  // namespace

TEST_CASE("MikkTSpace: a flat plane's frame is its UV axes, mirrored UVs flip the sign") {
  mesh::Mesh m = test::plane_grid(4);
  give_vertex_normals(m);
  const auto t = mesh::mikktspace_tangents(m);
  REQUIRE(t.size() == 3 * m.triangles.size());
  for (const auto& tg : t) {
    CHECK(tg[0] == doctest::Approx(1));
    CHECK(tg[1] == doctest::Approx(0).epsilon(1e-12));
    CHECK(tg[3] == 1.0);
  }
  // u = 1 - u: the tangent still points along +u (now -x) and the UV mapping is mirrored.
  mesh::Mesh mirrored = m;
  for (auto& uv : mirrored.uvs) uv[0] = 1 - uv[0];
  for (const auto& tg : mesh::mikktspace_tangents(mirrored)) {
    CHECK(tg[0] == doctest::Approx(-1));
    CHECK(tg[3] == -1.0);
  }
  mesh::Mesh bare = test::plane_grid(2);
  CHECK_THROWS_AS(mesh::mikktspace_tangents(bare), InputError);  // no normals
}

TEST_CASE("MikkTSpace: tangents are unit, perpendicular to the corner normal, along dP/du") {
  mesh::Vec3 centre;
  mesh::Mesh m = test::sphere_cap(12, 2.0, centre);
  give_vertex_normals(m);
  const auto t = mesh::mikktspace_tangents(m);
  double worst_perp = 0, worst_len = 0, worst_dir = 1;
  for (std::size_t tri = 0; tri < m.triangles.size(); ++tri)
    for (int c = 0; c < 3; ++c) {
      const auto& tg = t[3 * tri + std::size_t(c)];
      const mesh::Vec3 tv{tg[0], tg[1], tg[2]};
      const mesh::Vec3 n = m.normals[m.triangle_normals[tri][std::size_t(c)]];
      worst_perp = std::max(worst_perp, std::abs(mesh::dot(tv, n)));
      worst_len = std::max(worst_len, std::abs(mesh::length(tv) - 1));
      worst_dir = std::min(worst_dir, tv[0]);  // u runs along +x on the cap
      CHECK(tg[3] == 1.0);
    }
  CHECK(worst_perp < 1e-12);
  CHECK(worst_len < 1e-12);
  CHECK(worst_dir > 0.8);
  // One tangent per welded vertex: every corner at a vertex agrees (no seams here).
  std::vector<int> first(m.positions.size(), -1);
  double spread = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto v = m.triangles[i / 3][i % 3];
    if (first[v] < 0) first[v] = int(i);
    for (int c = 0; c < 3; ++c)
      spread = std::max(spread,
                        std::abs(t[i][std::size_t(c)] - t[std::size_t(first[v])][std::size_t(c)]));
  }
  CHECK(spread < 1e-12);
}

TEST_CASE("tangent-space maps decode back to the object-space normals, Y+ and Y-") {
  mesh::Vec3 centre;
  mesh::Mesh m = test::sphere_cap(6, 1.5, centre);
  give_vertex_normals(m);
  // Mirror half the cap's UVs' orientation by flipping u on the left half would make seams;
  // instead test a mirrored copy as a second mesh.
  mesh::Mesh mirrored = m;
  for (auto& uv : mirrored.uvs) uv[0] = 1 - uv[0];
  const int size = 64;
  for (const mesh::Mesh* mm : {&m, &mirrored}) {
    const auto tangents = mesh::mikktspace_tangents(*mm);
    const map::Map object = field_map(size, *mm, false);
    for (const auto green : {mesh::GreenAxis::y_up, mesh::GreenAxis::y_down}) {
      const map::Map ts = mesh::tangent_space_map(*mm, tangents, object, green, 2, "cap");
      double worst = 0;
      int checked = 0;
      for (std::size_t tri = 0; tri < mm->triangles.size(); ++tri)
        texels_of(*mm, tri, size, [&](int x, int y, const std::array<double, 3>& l) {
          const mesh::Vec3 value{ts.get(x, y, 0), ts.get(x, y, 1), ts.get(x, y, 2)};
          CHECK(std::abs(mesh::length(value) - 1) < 1e-5);
          const mesh::Vec3 back = mesh::decode_tangent_space(*mm, tangents, tri, l, value, green);
          const mesh::Vec3 truth{object.get(x, y, 0), object.get(x, y, 1), object.get(x, y, 2)};
          worst = std::max(worst, mesh::length(back - truth));
          ++checked;
        });
      CHECK(checked > 1000);
      CHECK(worst < 1e-5);
    }
    // The surface's own normals encode as (0, 0, 1); Y- stores the green axis negated.
    map::Map own(size, size, 3);
    const auto ts_up =
        mesh::tangent_space_map(*mm, tangents, object, mesh::GreenAxis::y_up, 0, "cap");
    const auto ts_down =
        mesh::tangent_space_map(*mm, tangents, object, mesh::GreenAxis::y_down, 0, "cap");
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        CHECK(ts_down.get(x, y, 1) == -ts_up.get(x, y, 1));
        CHECK(ts_down.get(x, y, 0) == ts_up.get(x, y, 0));
      }
  }
  CHECK(mesh::parse_green_axis("Y-") == mesh::GreenAxis::y_down);
  CHECK_THROWS_AS(mesh::parse_green_axis("z+"), InputError);
}

TEST_CASE("tangent-space maps: a mesh's own vertex normals encode as straight up") {
  mesh::Vec3 centre;
  mesh::Mesh m = test::sphere_cap(8, 2.0, centre);
  give_vertex_normals(m);
  const auto tangents = mesh::mikktspace_tangents(m);
  const int size = 64;
  // The object-space map of the interpolated vertex normals themselves.
  map::Map object(size, size, 3);
  for (std::size_t tri = 0; tri < m.triangles.size(); ++tri)
    texels_of(m, tri, size, [&](int x, int y, const std::array<double, 3>& l) {
      mesh::Vec3 n{0, 0, 0};
      for (int c = 0; c < 3; ++c)
        n = mesh::operator+(
            n, mesh::operator*(l[std::size_t(c)], m.normals[m.triangles[tri][std::size_t(c)]]));
      n = mesh::normalized(n);
      for (int c = 0; c < 3; ++c) object.set(x, y, c, float(n[std::size_t(c)]));
    });
  const auto ts = mesh::tangent_space_map(m, tangents, object, mesh::GreenAxis::y_up, 0, "cap");
  double worst = 0;
  for (std::size_t tri = 0; tri < m.triangles.size(); ++tri)
    texels_of(m, tri, size, [&](int x, int y, const std::array<double, 3>&) {
      worst = std::max(worst, 1.0 - double(ts.get(x, y, 2)));
    });
  CHECK(worst < 1e-6);
}

TEST_CASE("tangent-space maps: the padded gutter is unit normals, the covered texels untouched") {
  // Renderers filter (mip-map, bilinear) across a chart's edge into its gutter: a gutter texel
  // shorter than unit darkens the edge. The object-space normals alternate their tilt from texel
  // to texel, so that a plain mean of a gutter texel's sources is well short of unit.
  mesh::Vec3 centre;
  mesh::Mesh m = test::sphere_cap(8, 2.0, centre);
  give_vertex_normals(m);
  for (auto& uv : m.uvs) uv = {0.2 + 0.6 * uv[0], 0.2 + 0.6 * uv[1]};  // a chart with a gutter
  const auto tangents = mesh::mikktspace_tangents(m);
  const int size = 64, padding = 3;
  map::Map object(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double s = (x + y) % 2 ? 0.8 : -0.8;
      const mesh::Vec3 n = mesh::normalized({s, -s, 1.0});
      for (int c = 0; c < 3; ++c) object.set(x, y, c, float(n[std::size_t(c)]));
    }
  const auto bare = mesh::tangent_space_map(m, tangents, object, mesh::GreenAxis::y_up, 0, "cap");
  const auto padded =
      mesh::tangent_space_map(m, tangents, object, mesh::GreenAxis::y_up, padding, "cap");
  const auto bound = mesh::tangent_space_map(m, tangents, object, mesh::GreenAxis::y_up,
                                             mesh::bind_own_uvs(m, size, padding), "cap");
  int gutter = 0, covered = 0;
  double worst = 0, plain_shortest = 1;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const mesh::Vec3 v{padded.get(x, y, 0), padded.get(x, y, 1), padded.get(x, y, 2)};
      if (bare.get(x, y, 3) > 0) {  // covered: the padding leaves it as it was
        ++covered;
        for (int c = 0; c < 4; ++c) CHECK(padded.get(x, y, c) == bare.get(x, y, c));
        continue;
      }
      if (padded.get(x, y, 3) == 0) continue;  // beyond the padding
      ++gutter;
      CHECK(padded.get(x, y, 3) == 1.0f);  // coverage: the sources' mean
      worst = std::max(worst, std::abs(mesh::length(v) - 1));
      // What the plain mean of its covered neighbours would be, for the first round.
      mesh::Vec3 sum{0, 0, 0};
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= size || yy >= size || bare.get(xx, yy, 3) == 0) continue;
          for (int c = 0; c < 3; ++c) sum[std::size_t(c)] += bare.get(xx, yy, c);
          ++n;
        }
      if (n > 1) plain_shortest = std::min(plain_shortest, mesh::length(sum) / n);
    }
  CHECK(covered > 1000);
  CHECK(gutter > 100);
  CHECK(worst < 1e-6);
  CHECK(plain_shortest < 0.9);  // what an unnormalized mean would have written
  CHECK(test::max_abs_diff(bound, padded) < 1e-5);
}
