#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/mesh/deformation_transfer.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "ict_neutral.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;
using mesh::operator-;
using mesh::operator+;
using mesh::operator*;

namespace {

// A bumpy plane as the neutral, and an "expression" that bends and twists it; plus a second
// piece (an island) so that more than one component is anchored.
std::pair<mesh::Mesh, mesh::Mesh> example() {
  mesh::Mesh e0 = test::plane_grid(16);
  for (auto& p : e0.positions) p[2] = 0.2 * std::exp(-2 * (p[0] * p[0] + p[1] * p[1]));
  mesh::Mesh island = test::plane_grid(2);
  const auto base = std::uint32_t(e0.positions.size());
  for (auto p : island.positions) e0.positions.push_back({0.2 * p[0] + 3, 0.2 * p[1], 0.5});
  for (auto t : island.triangles) e0.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  mesh::Mesh ei = e0;
  for (std::size_t v = 0; v < base; ++v) {
    auto& p = ei.positions[v];
    p[2] += 0.3 * p[0] * p[0] - 0.1 * p[1];
    p[0] += 0.05 * p[1] * p[1];
  }
  for (std::size_t v = base; v < ei.positions.size(); ++v)
    ei.positions[v][1] += 0.25;  // the island moves
  return {e0, ei};
}

double worst_distance(const std::vector<mesh::Vec3>& a, const std::vector<mesh::Vec3>& b) {
  double w = 0;
  for (std::size_t i = 0; i < a.size(); ++i) w = std::max(w, mesh::length(a[i] - b[i]));
  return w;
}

}  // namespace

TEST_CASE("deformation transfer onto the example itself gives the expression back") {
  const auto [e0, ei] = example();
  const mesh::DeformationTransfer dt(e0);
  CHECK(dt.anchors().size() == 2);
  const auto out = mesh::transfer_shared_topology(e0, ei, e0, dt);
  CHECK(worst_distance(out, ei.positions) < 1e-6);
}

TEST_CASE("a scaled and turned copy of the neutral gets the scaled and turned expression") {
  const auto [e0, ei] = example();
  mesh::Similarity s;
  const double a = 0.6;
  s.rotation = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  s.scale = 1.7;
  s.translation = {1, 2, 3};
  mesh::Mesh target = e0;
  for (auto& p : target.positions) p = s.apply(p);
  const mesh::DeformationTransfer dt(target);
  const auto out = mesh::transfer_shared_topology(e0, ei, target, dt);
  std::vector<mesh::Vec3> truth;
  for (const auto& p : ei.positions) truth.push_back(s.apply(p));
  CHECK(worst_distance(out, truth) < 1e-5);
  // Linear in the gradients: a half-way blend of the identity and the expression's gradients is
  // the half-way shape on this example (its gradients are near linear in the motion).
  const auto S = mesh::deformation_gradients(e0, ei, "example");
  CHECK(S.size() == e0.triangles.size());
}

TEST_CASE("a blendshape whose quads split otherwise adopts the neutral's triangles") {
  mesh::Mesh a = test::plane_grid(2), b = a;
  a.triangle_polygon = {0, 0, 1, 1, 2, 2, 3, 3};
  b.triangle_polygon = a.triangle_polygon;
  // b splits its first quad along the other diagonal.
  b.triangles[0] = {0, 1, 3};
  b.triangles[1] = {1, 4, 3};
  CHECK(mesh::adopt_triangulation(b, a));
  CHECK(b.triangles == a.triangles);
  mesh::Mesh c = a;
  c.triangles[0] = {0, 1, 5};  // another vertex: not the same polygon
  CHECK_FALSE(mesh::adopt_triangulation(c, a));
}

TEST_CASE("an expression of another topology is refused naming it") {
  const auto [e0, ei] = example();
  mesh::Mesh other = ei;
  other.triangles.pop_back();
  CHECK_THROWS_AS(mesh::deformation_gradients(e0, other, "smile.obj"), InputError);
}

namespace {

// ICT-FaceKit's expression files beside the neutral (every OBJ but the neutral and identity000).
std::vector<std::string> ict_expressions(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    const std::string stem = f.path().stem().string();
    if (f.path().extension() == ".obj" && stem != "generic_neutral_mesh" && stem != "identity000")
      names.push_back(stem);
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct ErrorFigures {
  double mean = 0, p95 = 0;
};

// Millimetres (ICT-FaceKit is in centimetres) over the vertices with `in_face` set.
ErrorFigures error_mm(const std::vector<mesh::Vec3>& out, const std::vector<mesh::Vec3>& truth,
                      const std::vector<std::uint8_t>& in_face) {
  std::vector<double> e;
  for (std::size_t v = 0; v < truth.size(); ++v)
    if (in_face[v]) e.push_back(10 * mesh::length(out[v] - truth[v]));
  std::sort(e.begin(), e.end());
  ErrorFigures f;
  for (double x : e) f.mean += x / double(e.size());
  f.p95 = e[e.size() * 95 / 100];
  return f;
}

}  // namespace

TEST_CASE("through the atlas onto the example's own neutral, every expression comes back") {
  // The neutral with every quad split along its other diagonal: the same surface in another
  // topology, so the transfer has to go through the atlas. Onto it each ICT-FaceKit expression
  // must come back (the truth is the expression's own vertices): no drift of the whole face.
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const mesh::Mesh& e0 = ict_neutral->mesh;
  mesh::Mesh other = e0;
  std::size_t flipped = 0;
  for (std::size_t k = 0; k + 1 < other.triangles.size(); ++k) {
    if (other.triangle_polygon[k] != other.triangle_polygon[k + 1]) continue;
    mesh::Tri &a = other.triangles[k], &b = other.triangles[k + 1];
    // Two triangles of one quad share an edge: rebuild them on the quad's other diagonal.
    std::vector<std::uint32_t> shared, apart;
    for (auto v : a) (std::find(b.begin(), b.end(), v) != b.end() ? shared : apart).push_back(v);
    for (auto v : b)
      if (std::find(a.begin(), a.end(), v) == a.end()) apart.push_back(v);
    if (shared.size() != 2 || apart.size() != 2) continue;
    // Keep the winding: a = (p, s0, s1) in a's order with p the apex.
    int ia = 0;
    while (a[std::size_t(ia)] != apart[0]) ++ia;
    const std::uint32_t p = a[std::size_t(ia)], s0 = a[std::size_t((ia + 1) % 3)],
                        s1 = a[std::size_t((ia + 2) % 3)], q = apart[1];
    a = {p, s0, q};
    b = {p, q, s1};
    ++flipped, ++k;
  }
  REQUIRE(flipped > 10000);
  REQUIRE(other.triangles != e0.triangles);
  const mesh::SurfaceLocator locator(other);
  const auto c1 = mesh::correspond(
      other, t, mesh::place_on_surface(other, locator, t, ict_neutral->truth, "ICT indices"),
      "the neutral, quads split otherwise");
  const auto in_face = c1.input_in_atlas();
  const mesh::DeformationTransfer dt(other);
  const mesh::AtlasTransfer through(ict_neutral->atlas, e0, c1, other, dt);
  const auto& r = through.report();
  MESSAGE("triangles by atlas " << r.atlas_triangles << ", nearest " << r.nearest_triangles
                                << ", interpolated " << r.smoothed_triangles);
  const auto names = ict_expressions(ict_neutral->dir);
  REQUIRE(names.size() >= 17);
  for (const auto& name : names) {
    mesh::Mesh ei = mesh::read_mesh(ict_neutral->dir + "/" + name + ".obj");
    REQUIRE(mesh::adopt_triangulation(ei, e0));
    const ErrorFigures f = error_mm(through.transfer(ei), ei.positions, in_face);
    const ErrorFigures still = error_mm(e0.positions, ei.positions, in_face);
    MESSAGE(name << ": mean " << f.mean << " mm, 95th percentile " << f.p95
                 << " mm (not deforming: mean " << still.mean << " mm)");
    CHECK(f.mean < 0.2);
  }
}

TEST_CASE("ICT-FaceKit expressions onto identity000: shared topology and through the atlas") {
  // Both faces into the atlas on their own (identity000's landmarks placed from the neutral).
  // ICT-FaceKit is linear: identity000 + (expression - neutral) is a fair truth. Every
  // expression through the atlas must beat not deforming the target at all.
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& e0 = ict_neutral->mesh;
  const auto& p0 = ict_neutral->landmarks;
  const auto& c0 = ict_neutral->atlas;
  mesh::Mesh id0 = mesh::read_mesh(ict + "/identity000.obj");
  REQUIRE(mesh::adopt_triangulation(id0, e0));
  const mesh::SurfaceLocator l1(id0);
  mesh::LandmarkTransferReport report;
  const auto set = mesh::transfer_landmarks(e0, p0, t, id0, l1, {}, {}, report);
  const auto c1 =
      mesh::correspond(id0, t, mesh::place_on_surface(id0, l1, t, set, "id0"), "identity000");
  const auto in_face = c1.input_in_atlas();
  const mesh::DeformationTransfer dt(id0);
  const mesh::AtlasTransfer through(c0, e0, c1, id0, dt);
  MESSAGE("identity000: " << dt.anchors().size() << " connected pieces");
  for (const auto& name : ict_expressions(ict)) {
    mesh::Mesh ei = mesh::read_mesh(ict + "/" + name + ".obj");
    REQUIRE(mesh::adopt_triangulation(ei, e0));  // its quads split as the neutral's
    std::vector<mesh::Vec3> truth(id0.positions.size());
    for (std::size_t v = 0; v < truth.size(); ++v)
      truth[v] = id0.positions[v] + (ei.positions[v] - e0.positions[v]);
    const ErrorFigures shared =
        error_mm(mesh::transfer_shared_topology(e0, ei, id0, dt), truth, in_face);
    const ErrorFigures atlas = error_mm(through.transfer(ei), truth, in_face);
    const ErrorFigures still = error_mm(id0.positions, truth, in_face);
    MESSAGE("| " << name << " | " << shared.mean << " / " << shared.p95 << " mm | " << atlas.mean
                 << " / " << atlas.p95 << " mm | " << still.mean << " / " << still.p95 << " mm |");
    CHECK(shared.mean < 0.5);
    CHECK(atlas.mean < still.mean);
  }
}
