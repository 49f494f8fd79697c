#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "furrow/error.hpp"
#include "furrow/mesh/align.hpp"
#include "furrow/mesh/correspondence.hpp"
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

// The grid template's vertices on a face: the points above (x, y) of the template's layout.
std::vector<mesh::SurfacePoint> grid_landmarks(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                               bool on_sphere, const mesh::Vec3& centre = {},
                                               double radius = 1) {
  const mesh::SurfaceLocator locator(face);
  std::vector<mesh::SurfacePoint> out;
  for (const auto& v : t.vertices) {
    const double x = 2 * v.uv[0] - 1, y = 2 * v.uv[1] - 1;
    mesh::Vec3 p{x, y, 0};
    if (on_sphere)
      p = centre + radius * mesh::normalized({std::tan(x * 0.5), std::tan(y * 0.5), 1.0});
    out.push_back(locator.closest(p));
  }
  return out;
}

}  // namespace

TEST_CASE(
    "a plane: landmarks land exactly on their template corners, and the atlas is the plane's "
    "affine image") {
  const mesh::Mesh plane = test::plane_grid(24);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = mesh::correspond(plane, t, grid_landmarks(plane, t, false), "plane");
  CHECK(c.report.flipped == 0);
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    const auto v = std::size_t(c.landmark_vertex[i]);
    CHECK(c.atlas_uv[v][0] == doctest::Approx(t.vertices[i].uv[0]).epsilon(1e-12));
    CHECK(c.atlas_uv[v][1] == doctest::Approx(t.vertices[i].uv[1]).epsilon(1e-12));
  }
  // On a plane whose template is an affine image of it the atlas is near that affine map (mean
  // value coordinates reproduce linear functions; the traced borders are straight in the
  // flattened domain, which a conformal flattening keeps close to straight on the plane).
  double worst = 0;
  for (std::size_t v = 0; v < c.mesh.positions.size(); ++v) {
    if (!c.in_atlas[v]) continue;
    const auto& p = c.mesh.positions[v];
    worst = std::max({worst, std::abs(c.atlas_uv[v][0] - (p[0] + 1) / 2),
                      std::abs(c.atlas_uv[v][1] - (p[1] + 1) / 2)});
  }
  MESSAGE("plane: atlas departs from the affine map by " << worst);
  CHECK(worst < 0.03);
  // Outside the template's chart (|x| or |y| > 0.8) nothing is in the atlas.
  CHECK(c.report.faces_dropped > 0);
  CHECK(c.report.faces_in_atlas > 0);
  for (const auto& p : c.report.patches) CHECK(p.l2_stretch < 1.05);
}

TEST_CASE(
    "a sphere cap: bijective parameterization, and a face of the same topology takes the fast "
    "path") {
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(30, 2.0, centre);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = mesh::correspond(cap, t, grid_landmarks(cap, t, true, centre, 2.0), "cap");
  CHECK(c.report.flipped == 0);
  for (const auto& p : c.report.patches) {
    CHECK(p.flipped == 0);
    CHECK(p.l2_stretch < 1.2);
  }
  // The same cap moved: same topology, so the saved UVs carry over and still unfold.
  mesh::Mesh moved = cap;
  for (auto& p : moved.positions) p = p + mesh::Vec3{0.5, -0.25, 3.0};
  const auto fast = mesh::correspond_like(moved, c, "moved cap");
  CHECK(fast.report.flipped == 0);
  CHECK(fast.mesh.triangles == c.mesh.triangles);
  for (std::size_t v = 0; v < c.mesh.positions.size(); ++v)
    CHECK(mesh::length(fast.mesh.positions[v] -
                       (c.mesh.positions[v] + mesh::Vec3{0.5, -0.25, 3.0})) < 1e-9);
  test::ScratchDir dir;
  mesh::write_correspondence(dir.file("cap.json"), c, t, "cap");
  const auto back = mesh::read_correspondence(dir.file("cap.json"), moved, t);
  CHECK(back.input_uv() == c.input_uv());
  CHECK_THROWS_AS(mesh::read_correspondence(dir.file("cap.json"), test::plane_grid(3), t),
                  InputError);
  // The same vertex count is not the same topology: the cap with two vertices swapped (its
  // triangles renumbered to match, the same surface) is refused, from memory and from the file.
  mesh::Mesh swapped = cap;
  std::swap(swapped.positions[0], swapped.positions[1]);
  for (auto& tri : swapped.triangles)
    for (auto& v : tri) v = v == 0 ? 1 : (v == 1 ? 0 : v);
  CHECK(mesh::topology_hash(swapped) != mesh::topology_hash(cap));
  CHECK(mesh::topology_hash(moved) == mesh::topology_hash(cap));
  CHECK_THROWS_WITH_AS(mesh::correspond_like(swapped, c, "swapped"),
                       doctest::Contains("but other triangles or its vertices in another order"),
                       InputError);
  CHECK_THROWS_WITH_AS(mesh::read_correspondence(dir.file("cap.json"), swapped, t),
                       doctest::Contains("with other triangles, or its vertices in another order"),
                       InputError);
  // A triangle index that is no 32-bit index (nlohmann's get of -1.0 as one was undefined
  // behaviour, found by tests/fuzz fuzz_correspondence).
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir.file("cap.json")));
  j["working"]["triangles"][0] = -1.0;
  std::ofstream(dir.file("bad.json")) << j.dump();
  CHECK_THROWS_WITH_AS(mesh::read_correspondence(dir.file("bad.json"), moved, t),
                       doctest::Contains("expected a whole number from 0 to 4294967295, not -1.0"),
                       InputError);
}

TEST_CASE(
    "a face with a triangle given twice and one naming a vertex twice corresponds, saying so") {
  // Scans carry such stray triangles; taken as surface they made the region no manifold.
  const mesh::Mesh plane = test::plane_grid(24);
  const mesh::FaceTemplate t = test::grid_template();
  mesh::Mesh messy = plane;
  const mesh::Tri& middle = plane.triangles[plane.triangles.size() / 2];
  for (const mesh::Tri& extra :
       {middle, mesh::Tri{middle[1], middle[2], middle[0]},
        mesh::Tri{plane.triangles[0][0], plane.triangles[0][0], plane.triangles[0][1]}}) {
    messy.triangles.push_back(extra);
    if (messy.has_uvs()) messy.triangle_uvs.push_back(extra);
    if (messy.has_normals()) messy.triangle_normals.push_back(extra);
    if (!messy.triangle_polygon.empty())
      messy.triangle_polygon.push_back(std::uint32_t(messy.triangle_polygon.size()));
  }
  const auto clean = mesh::correspond(plane, t, grid_landmarks(plane, t, false), "plane");
  const auto c = mesh::correspond(messy, t, grid_landmarks(messy, t, false), "messy plane");
  CHECK(c.mesh.triangles.size() == clean.mesh.triangles.size());
  CHECK(c.report.faces_in_atlas == clean.report.faces_in_atlas);
  CHECK(std::any_of(c.report.warnings.begin(), c.report.warnings.end(), [](const std::string& w) {
    return w.find("3 triangle(s) of the face region left out") != std::string::npos;
  }));
}

TEST_CASE("the alignment's start ignores a vertex no triangle uses") {
  const mesh::Mesh ref = test::plane_grid(8);
  const mesh::FaceTemplate t = test::grid_template();
  const auto points = grid_landmarks(ref, t, false);
  const mesh::SurfaceLocator locator(ref);
  mesh::Mesh face = ref;
  const auto plain = mesh::frontmost_start(points, locator, face, 1.0);
  face.positions.push_back({50, 50, 50});  // a stray vertex far in front, in no triangle
  face.positions.push_back({-50, -50, -50});
  const auto stray = mesh::frontmost_start(points, locator, face, 1.0);
  CHECK(mesh::length(stray.translation - plain.translation) == 0.0);
}

TEST_CASE("landmarks out of order are refused naming the folded patches") {
  const mesh::Mesh plane = test::plane_grid(12);
  const mesh::FaceTemplate t = test::grid_template();
  auto lm = grid_landmarks(plane, t, false);
  std::swap(lm[0], lm[2]);  // g00 <-> g02: the bottom row reversed
  try {
    mesh::correspond(plane, t, lm, "swapped");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("folded") != std::string::npos);
    CHECK(std::string(e.what()).find("g0") != std::string::npos);
  }
}

TEST_CASE("atlas locator: an atlas point finds its place on the surface") {
  const mesh::Mesh plane = test::plane_grid(10);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = mesh::correspond(plane, t, grid_landmarks(plane, t, false), "plane");
  const mesh::AtlasLocator loc(c);
  std::uint32_t tri;
  std::array<double, 3> bary;
  REQUIRE(loc.locate({0.37, 0.61}, tri, bary));
  const auto p = loc.position(tri, bary);
  CHECK(std::abs(p[0] - (2 * 0.37 - 1)) < 0.01);
  CHECK(std::abs(p[1] - (2 * 0.61 - 1)) < 0.01);
  CHECK(p[2] == doctest::Approx(0));
  CHECK_FALSE(loc.locate({0.02, 0.02}, tri, bary));
}

TEST_CASE("landmark transfer: a reference moved, turned and scaled gets its landmarks back") {
  // A face-like bump (a sphere would let ICP slide), its landmarks above the template's layout.
  mesh::Mesh ref = test::plane_grid(60);
  for (auto& p : ref.positions)
    p[2] = 0.5 * std::exp(-3 * (p[0] * p[0] + p[1] * p[1])) + 0.2 * p[0] * p[1] + 0.1 * p[0];
  const mesh::FaceTemplate t = test::grid_template();
  const mesh::SurfaceLocator ref_locator(ref);
  std::vector<mesh::SurfacePoint> ref_points;
  for (const auto& v : t.vertices) {
    const double x = 2 * v.uv[0] - 1, y = 2 * v.uv[1] - 1;
    ref_points.push_back(ref_locator.project_along({x, y, 0}, {0, 0, 1}));
  }
  // The face: the reference turned 10 degrees about y, scaled 1.3 and moved.
  mesh::Similarity s;
  const double a = 10.0 * M_PI / 180;
  s.rotation = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
  s.scale = 1.3;
  s.translation = {0.2, -0.1, 0.4};
  mesh::Mesh face = ref;
  for (auto& p : face.positions) p = s.apply(p);
  const mesh::SurfaceLocator locator(face);
  // Start from a rough guess (moved and scaled, not turned) and let ICP find the rest.
  mesh::Similarity start;
  start.scale = 1.2;
  start.translation = s.translation;
  mesh::LandmarkTransferReport report;
  mesh::IcpOptions icp;
  icp.iterations = 300;
  const auto set = mesh::transfer_landmarks(ref, ref_points, t, face, locator, start, icp, report);
  double worst = 0;
  for (std::size_t i = 0; i < t.vertices.size(); ++i)
    worst = std::max(worst, mesh::length(set.points[i].point - s.apply(ref_points[i].position)));
  CHECK(report.icp.transform.scale == doctest::Approx(1.3).epsilon(5e-3));
  CHECK(worst < 0.02);  // 1% of the face's size
}

TEST_CASE("the shared faces correspond without flips, identity000's accuracy against the truth") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const auto data = test::shared_data_dir();  // the other shared faces beside ICT-FaceKit
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& neutral = ict_neutral->mesh;
  const mesh::SurfaceLocator& neutral_locator = *ict_neutral->locator;
  const auto& truth = ict_neutral->truth;
  const auto& neutral_points = ict_neutral->landmarks;
  const auto& cn = ict_neutral->atlas;
  CHECK(cn.report.flipped == 0);

  // identity000 placed from the neutral as if its topology differed.
  const mesh::Mesh id0 = mesh::read_mesh(ict + "/identity000.obj");
  const mesh::SurfaceLocator id0_locator(id0);
  mesh::LandmarkTransferReport report;
  const auto placed =
      mesh::transfer_landmarks(neutral, neutral_points, t, id0, id0_locator, {}, {}, report);
  double sum = 0, worst = 0;
  int n = 0;
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    if (!truth.points[i].given) continue;
    const double e = 10 * mesh::length(placed.points[i].point -
                                       id0.positions[std::size_t(truth.points[i].vertex)]);
    sum += e, worst = std::max(worst, e), ++n;
  }
  MESSAGE("identity000 landmark placement: mean " << sum / n << " mm, max " << worst << " mm");
  CHECK(sum / n < 1.0);
  CHECK(worst < 3.0);
  const auto c0 = mesh::correspond(
      id0, t, mesh::place_on_surface(id0, id0_locator, t, placed, "placed"), "identity000");
  CHECK(c0.report.flipped == 0);
  // Each identity000 vertex found on the neutral by its atlas UV, against the neutral's own vertex.
  const mesh::AtlasLocator on_neutral(cn);
  const auto uv0 = c0.input_uv();
  const auto in0 = c0.input_in_atlas();
  std::vector<double> err;
  for (std::size_t v = 0; v < uv0.size(); ++v) {
    std::uint32_t tri;
    std::array<double, 3> bary;
    if (in0[v] && on_neutral.locate(uv0[v], tri, bary, 1e-4))
      err.push_back(10 * mesh::length(on_neutral.position(tri, bary) - neutral.positions[v]));
  }
  std::sort(err.begin(), err.end());
  double mean = 0;
  for (double e : err) mean += e;
  mean /= double(err.size());
  MESSAGE("identity000 -> neutral correspondence: mean "
          << mean << " mm, 95th percentile " << err[err.size() * 95 / 100] << " mm over "
          << err.size() << " vertices");
  CHECK(err.size() > 4000);
  CHECK(mean < 1.0);
  CHECK(err[err.size() * 95 / 100] < 2.0);

  // Lee Perry-Smith: landmarks from the neutral, then the atlas without flips.
  const mesh::Mesh lps =
      mesh::read_mesh((data / "leeperrysmith/LPSHead_head_quads_mcguire.obj").string());
  const mesh::SurfaceLocator lps_locator(lps);
  const auto lps_set = mesh::transfer_landmarks(
      neutral, neutral_points, t, lps, lps_locator,
      mesh::frontmost_start(neutral_points, neutral_locator, lps), {}, report);
  const auto clps = mesh::correspond(
      lps, t, mesh::place_on_surface(lps, lps_locator, t, lps_set, "placed"), "LPS");
  CHECK(clps.report.flipped == 0);
  CHECK(clps.report.faces_in_atlas > 10000);
}

TEST_CASE("a patch that the midline's trace leaves as two disks touching at a vertex is solved") {
  // Landmarks on the MediaPipe face as a clang build placed them: face68's midline, traced
  // exactly through a vertex of the symmetric mesh, leaves one patch as two disks that share
  // that vertex. Each is parameterized on its own (one solve over both read outside CGAL's
  // matrix).
  const auto data = test::shared_data_or_skip("mediapipe");
  if (data.empty()) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const mesh::Mesh mp = mesh::read_mesh((data / "canonical_face_model.obj").string());
  const mesh::SurfaceLocator locator(mp);
  const auto set = mesh::read_landmarks(
      std::string(FURROW_SOURCE_DIR) + "/tests/data/mediapipe_midline_pinch.landmarks.json", t);
  const auto c = mesh::correspond(mp, t, mesh::place_on_surface(mp, locator, t, set, "MediaPipe"),
                                  "MediaPipe");
  CHECK(c.report.flipped == 0);
  CHECK(c.report.problems.empty());
}

TEST_CASE("a face corresponded like another has its own UVs or none, whatever the other had") {
  // furrow resample --correspondence had resampled into the reference's layout a face without
  // UVs, and refused a face with UVs whose correspondence was made without them.
  const auto ict = test::ict_neutral_or_skip();
  if (!ict) return;
  REQUIRE(ict->atlas.mesh.has_uvs());
  mesh::Mesh bare = ict->mesh;
  bare.uvs.clear();
  bare.triangle_uvs.clear();
  const auto without = mesh::correspond_like(bare, ict->atlas, "bare");
  CHECK_FALSE(without.mesh.has_uvs());
  mesh::Mesh mirrored = ict->mesh;
  for (auto& uv : mirrored.uvs) uv = {1 - uv[0], uv[1]};
  const auto from_bare = mesh::correspond_like(mirrored, without, "mirrored");
  const auto from_uvs = mesh::correspond_like(mirrored, ict->atlas, "mirrored");
  REQUIRE(from_bare.mesh.has_uvs());
  REQUIRE(from_uvs.mesh.triangle_uvs.size() == from_bare.mesh.triangle_uvs.size());
  double off = 0;
  std::size_t compared = 0;
  for (std::size_t t = 0; t < from_bare.mesh.triangles.size(); ++t) {
    if (from_bare.input_triangle[t] < 0) continue;  // a closed hole's: no UVs of the face
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& a = from_bare.mesh.uvs[from_bare.mesh.triangle_uvs[t][k]];
      const auto& b = from_uvs.mesh.uvs[from_uvs.mesh.triangle_uvs[t][k]];
      off = std::max({off, std::abs(a[0] - b[0]), std::abs(a[1] - b[1])});
      ++compared;
    }
  }
  CHECK(compared > 1000);
  CHECK(off < 1e-12);
}
