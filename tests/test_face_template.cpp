#include <doctest/doctest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;

TEST_CASE(
    "the built-in face68 template: 68 iBUG points, derived forehead, convex connected patches") {
  const mesh::FaceTemplate& t = mesh::default_face_template();
  CHECK(t.name == "face68");
  std::set<int> ibug;
  std::size_t derived = 0;
  for (const auto& v : t.vertices) {
    if (v.ibug68 >= 0) ibug.insert(v.ibug68);
    if (v.is_derived()) ++derived;
  }
  CHECK(ibug.size() == 68);
  CHECK(derived >= 12);
  CHECK(t.patches.size() >= 24);
  // Every region on both sides of the midline (tests/test_template_coverage.cpp measures them).
  for (const char* r :
       {"forehead", "brow", "glabella", "eye", "cheek", "nose", "mouth", "lips", "chin"})
    CHECK_MESSAGE(t.regions_named(r).size() == 2, r);
  for (const auto& p : t.patches) {
    const std::string r = mesh::region_without_side(p.region);
    if (r == "nose" || r == "eye" || r == "lips") CHECK(p.masked);
  }
  // The eye and mouth openings are holes bounded by patch borders: the inner eye contour edges
  // and the inner lip edges have a patch on one side only.
  const auto sides = t.edge_patches();
  const auto edges = t.edges();
  int border_on_openings = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& a = t.vertices[std::size_t(edges[i][0])];
    const auto& b = t.vertices[std::size_t(edges[i][1])];
    const bool inner_lip = a.ibug68 >= 60 && b.ibug68 >= 60;
    const bool eye = a.ibug68 >= 36 && a.ibug68 <= 47 && b.ibug68 >= 36 && b.ibug68 <= 47 &&
                     (a.ibug68 <= 41) == (b.ibug68 <= 41);
    if ((inner_lip || eye) && (sides[i][0] < 0 || sides[i][1] < 0)) ++border_on_openings;
  }
  CHECK(border_on_openings == 8 + 6 + 6);
  // The JSON round trip is exact.
  CHECK(mesh::face_template_to_json(mesh::parse_face_template(
            mesh::face_template_to_json(t), "round trip")) == mesh::face_template_to_json(t));
}

TEST_CASE("templates that break the rules are refused naming the rule") {
  mesh::FaceTemplate t = test::grid_template();
  mesh::validate(t, "grid");
  const auto refused = [](mesh::FaceTemplate bad, const char* needle) {
    try {
      mesh::validate(bad, "bad");
    } catch (const InputError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(needle) != std::string::npos, e.what());
      return;
    }
    FAIL("accepted: " << needle);
  };
  mesh::FaceTemplate cw = t;
  std::swap(cw.patches[0].vertices[1], cw.patches[0].vertices[2]);
  refused(cw, "convex counter-clockwise");
  mesh::FaceTemplate dup = t;
  dup.vertices[1].name = dup.vertices[0].name;
  refused(dup, "used twice");
  mesh::FaceTemplate apart = t;
  apart.vertices.push_back({"a", {0.9, 0.9}, -1, {}});
  apart.vertices.push_back({"b", {0.95, 0.9}, -1, {}});
  apart.vertices.push_back({"c", {0.95, 0.95}, -1, {}});
  apart.patches.push_back({{9, 10, 11}, "cheek", false});
  refused(apart, "not connected");
  mesh::FaceTemplate weights = t;
  weights.vertices.push_back({"d", {0.5, 0.95}, -1, {{"g00", 0.5}, {"g01", 0.2}}});
  refused(weights, "summing to");
  try {
    mesh::parse_face_template(
        R"({"format":"furrow-face-template","version":1,"vertices":[],"patches":[{"vertices":["x"]}]})",
        "t.json");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("'x'") != std::string::npos);
  }
}

TEST_CASE("a template's whole numbers that no int holds are refused, not converted") {
  // nlohmann's get<int>() of 2.5e80 was undefined behaviour (found by tests/fuzz,
  // fuzz_face_template).
  nlohmann::json j = nlohmann::json::parse(mesh::default_face_template_json());
  j["vertices"][0]["ibug68"] = 2.5e80;
  CHECK_THROWS_WITH_AS(mesh::parse_face_template(j.dump(), "big.json"),
                       doctest::Contains("expected a whole number"), InputError);
  j["vertices"][0]["ibug68"] = 3.5;
  CHECK_THROWS_AS(mesh::parse_face_template(j.dump(), "half.json"), InputError);
}

TEST_CASE("patch locator: barycentric inside triangles, none outside the chart") {
  const mesh::FaceTemplate t = test::grid_template();
  const mesh::PatchLocator loc(t);
  const auto p = loc.locate({0.5, 0.5});  // the template's centre vertex g11
  REQUIRE(p.patch >= 0);
  double sum = 0;
  for (double w : p.weights) sum += w;
  CHECK(sum == doctest::Approx(1));
  CHECK(loc.locate({0.01, 0.01}).patch == -1);
  const auto q = loc.locate({0.3, 0.2});
  REQUIRE(q.patch >= 0);
  // The weights reproduce the point.
  double u = 0, v = 0;
  for (std::size_t k = 0; k < t.patches[std::size_t(q.patch)].vertices.size(); ++k) {
    u += q.weights[k] * t.vertices[std::size_t(t.patches[std::size_t(q.patch)].vertices[k])].uv[0];
    v += q.weights[k] * t.vertices[std::size_t(t.patches[std::size_t(q.patch)].vertices[k])].uv[1];
  }
  CHECK(u == doctest::Approx(0.3));
  CHECK(v == doctest::Approx(0.2));
}

TEST_CASE(
    "landmark files: furrow's, iBUG lists and ICT-FaceKit's indices, errors name the landmark") {
  const mesh::FaceTemplate& t = mesh::default_face_template();
  std::string ibug = R"({"ibug68":[)";
  for (int i = 0; i < 68; ++i) ibug += std::to_string(i) + (i < 67 ? "," : "]}");
  const auto set = mesh::parse_landmarks(ibug, t, "list");
  CHECK(set.points[std::size_t(t.vertex_index("nose_30"))].vertex == 30);
  CHECK_FALSE(set.points[std::size_t(t.vertex_index("forehead_1"))].given);
  const auto own = mesh::parse_landmarks(
      R"({"format":"furrow-landmarks","version":1,"template":"face68","landmarks":{"jaw_00":{"vertex":5},"nose_30":{"point":[1,2,3]}}})",
      t, "own");
  CHECK(own.points[0].vertex == 5);
  CHECK(own.points[std::size_t(t.vertex_index("nose_30"))].point[2] == 3);
  CHECK_THROWS_AS(mesh::parse_landmarks(R"({"ibug68":[1,2,3]})", t, "short"), InputError);
  // -1 is no vertex index: refused, not read as a point at the origin.
  std::string negative = R"({"ibug68":[)";
  for (int i = 0; i < 68; ++i) negative += std::to_string(i == 62 ? -1 : i) + (i < 67 ? "," : "]}");
  try {
    mesh::parse_landmarks(negative, t, "negative");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK_MESSAGE(std::string(e.what()).find("has vertex -1, expected >= 0") != std::string::npos,
                  e.what());
  }
  CHECK_THROWS_AS(
      mesh::parse_landmarks(
          R"({"format":"furrow-landmarks","version":1,"landmarks":{"nose_99":{"vertex":1}}})", t,
          "x"),
      InputError);
  // A placed vertex missing: place_on_surface names it.
  const mesh::Mesh plane = test::plane_grid(2);
  const mesh::SurfaceLocator locator(plane);
  try {
    mesh::place_on_surface(plane, locator, t, own, "own.json");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("jaw_01") != std::string::npos);
  }
}

TEST_CASE("the committed face68.json is what the generator makes from ICT-FaceKit") {
  // The generator runs as its own ctest (template.regenerates); here: the embedded copy is the
  // committed file.
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/templates/face68.json");
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == mesh::default_face_template_json());
}
