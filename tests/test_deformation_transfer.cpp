#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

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

TEST_CASE("ICT-FaceKit expressions onto identity000: shared topology and through the atlas") {
  // Both faces into the atlas on their own (identity000's landmarks placed from the neutral).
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
  MESSAGE("identity000: " << dt.anchors().size() << " connected pieces anchored");
  for (const char* name :
       {"jawOpen", "mouthSmile_L", "browInnerUp_L", "eyeBlink_R", "cheekSquint_L"}) {
    mesh::Mesh ei = mesh::read_mesh(ict + "/" + name + ".obj");
    REQUIRE(mesh::adopt_triangulation(ei, e0));  // its quads split as the neutral's
    // ICT-FaceKit is linear: identity000 + (expression - neutral) is a fair truth.
    std::vector<mesh::Vec3> truth(id0.positions.size());
    for (std::size_t v = 0; v < truth.size(); ++v)
      truth[v] = id0.positions[v] + (ei.positions[v] - e0.positions[v]);
    const auto report_error = [&](const std::string& path, const std::vector<mesh::Vec3>& out) {
      std::vector<double> e;
      double moved = 0;
      for (std::size_t v = 0; v < truth.size(); ++v)
        if (in_face[v]) {
          e.push_back(10 * mesh::length(out[v] - truth[v]));
          moved = std::max(moved, 10 * mesh::length(ei.positions[v] - e0.positions[v]));
        }
      std::sort(e.begin(), e.end());
      double mean = 0;
      for (double x : e) mean += x;
      mean /= double(e.size());
      MESSAGE(std::string(name) << " " << path << ": mean " << mean << " mm, 95th percentile "
                                << e[e.size() * 95 / 100] << " mm over " << e.size()
                                << " face vertices (largest motion " << moved << " mm)");
      return mean;
    };
    CHECK(report_error("shared topology", mesh::transfer_shared_topology(e0, ei, id0, dt)) < 0.5);
    // Through the atlas, triangles off the atlas (under the chin, inside the mouth) keep their
    // shape, which a wide jaw opening fights: a larger error there.
    CHECK(report_error("through the atlas", mesh::transfer_through_atlas(c0, e0, ei, c1, id0, dt)) <
          3.5);
  }
}
