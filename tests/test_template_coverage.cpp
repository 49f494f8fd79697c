// The default template covers the wrinkles (issue 16, item 5), measured on ICT-FaceKit's
// generic neutral and its own expressions: the forehead up to where its brow expressions stop
// moving the skin, the skin at the outer eye corners (crow's feet) kept while the lids stay
// masked, and regions split into left and right at the midline so that a one-sided motion
// drives its own side.
#include <doctest/doctest.h>

#include <cmath>
#include <map>

#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/blend_fit.hpp"
#include "furrow/pipeline/sequence_input.hpp"
#include "ict_neutral.hpp"

using namespace furrow;
using mesh::operator+;
using mesh::operator-;

namespace {

const mesh::Vec3& landmark(const test::IctNeutral& ict, int ibug) {
  return ict.mesh.positions[ict.truth.points[std::size_t(ibug)].vertex];
}

}  // namespace

TEST_CASE("face68 reaches as high on the forehead as ICT-FaceKit's brow expressions move it") {
  const auto ict = test::ict_neutral_or_skip();
  if (!ict) return;
  const auto in_atlas = ict->atlas.input_in_atlas();
  const double brows = 0.5 * (landmark(*ict, 19)[1] + landmark(*ict, 24)[1]);
  // Every vertex above the brows, weighted by how far the brow expressions move it: the share
  // of that motion the atlas covers.
  double moved = 0, covered = 0;
  for (const char* name : {"browInnerUp_L", "browInnerUp_R", "browOuterUp_L", "browOuterUp_R",
                           "browDown_L", "browDown_R"}) {
    const mesh::Mesh e = mesh::read_mesh(ict->dir + "/" + name + ".obj");
    for (std::size_t v = 0; v < e.positions.size(); ++v) {
      if (ict->mesh.positions[v][1] < brows) continue;
      const double d = mesh::length(e.positions[v] - ict->mesh.positions[v]);
      moved += d;
      if (in_atlas[v]) covered += d;
    }
  }
  MESSAGE("brow expressions' motion above the brows in the atlas: " << 100 * covered / moved
                                                                    << "%");
  // What is left out lies on the temples beyond the ends of the brows, where hair begins on
  // most heads, and in the last few millimetres where the forehead turns back to the scalp
  // (ICT-FaceKit's shapes drag both a fraction of a millimetre); the old chart, ending at 0.42
  // of the brow-to-chin height, kept 91%.
  CHECK(covered / moved > 0.94);
}

TEST_CASE("face68 keeps the skin at the outer eye corners and masks the lids") {
  const auto ict = test::ict_neutral_or_skip();
  if (!ict) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const auto f = mesh::vertex_fields(ict->atlas, t, 0.5);  // ICT is in cm: 5 mm
  const auto& m = ict->atlas.mesh;
  for (const auto& [outer, inner] : {std::pair{36, 39}, std::pair{45, 42}}) {
    // Crow's feet: a fan 8 to 18 mm out from the outer corner, up to 45 degrees above and
    // below the line through the eye's corners (seen from the front).
    const mesh::Vec3 c = landmark(*ict, outer), i = landmark(*ict, inner);
    const double lx = c[0] - i[0], ly = c[1] - i[1], ll = std::hypot(lx, ly);
    float lowest = 1;
    std::size_t fan = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      const double dx = m.positions[v][0] - c[0], dy = m.positions[v][1] - c[1];
      const double r = std::hypot(dx, dy);
      if (r < 0.8 || r > 1.8 || m.positions[v][2] < c[2] - 2.5) continue;
      if ((dx * lx + dy * ly) / (r * ll) < std::cos(45 * M_PI / 180)) continue;
      ++fan;
      lowest = std::min(lowest, f.transfer[v]);
    }
    MESSAGE("eye corner " << outer << ": " << fan << " vertices, lowest transfer weight "
                          << lowest);
    CHECK(fan > 50);
    CHECK(lowest > 0.99f);
    // The lids: the lash line between the corners carries nothing.
    for (int lid :
         outer == 36 ? std::vector<int>{37, 38, 40, 41} : std::vector<int>{43, 44, 46, 47}) {
      const auto w = ict->atlas.landmark_vertex[std::size_t(lid)];
      REQUIRE(w >= 0);
      CHECK_MESSAGE(f.transfer[std::size_t(w)] == 0.0f, "lid point " << lid);
    }
  }
}

TEST_CASE("face68's regions have a left and a right side, feathered across the midline") {
  const auto ict = test::ict_neutral_or_skip();
  if (!ict) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const auto regions = t.regions();
  for (const auto& r : regions) {
    const bool sided =
        r.size() > 2 && (r.substr(r.size() - 2) == "_l" || r.substr(r.size() - 2) == "_r");
    CHECK_MESSAGE(sided, r);
    if (sided)
      CHECK_MESSAGE(t.region_id(r.substr(0, r.size() - 1) + (r.back() == 'l' ? "r" : "l")) >= 0, r);
  }
  // A side-less name names both sides.
  CHECK(t.regions_named("forehead").size() == 2);
  CHECK(t.regions_named("forehead_l").size() == 1);
  CHECK(t.regions_named("nowhere").empty());
  const auto f = mesh::vertex_fields(ict->atlas, t, 0.5);
  const auto& m = ict->atlas.mesh;
  double midline_l = 0, midline_n = 0;
  std::size_t wrong_side = 0;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const double x = m.positions[v][0];  // ICT-FaceKit's left (its _L expressions) is +x
    double left = 0, right = 0;
    for (std::size_t r = 0; r < regions.size(); ++r)
      (regions[r].back() == 'l' ? left : right) += f.region_weights[r][v];
    if ((x > 0.6 && right != 0) || (x < -0.6 && left != 0)) ++wrong_side;
    if (std::abs(x) < 0.05 && m.positions[v][1] > landmark(*ict, 27)[1]) {
      midline_l += left;
      ++midline_n;
    }
  }
  CHECK(wrong_side == 0);
  // On the forehead's midline both sides weigh alike.
  REQUIRE(midline_n > 0);
  CHECK(midline_l / midline_n == doctest::Approx(0.5).epsilon(0.1));
}

TEST_CASE("a one-sided capture fitted with symmetric expressions drives its own side") {
  const auto ict = test::ict_neutral_or_skip();
  if (!ict) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  // A symmetric smile and brow raise made from ICT's one-sided ones; the capture smiles and
  // raises its brows on the left only.
  const auto& n = ict->mesh.positions;
  const auto read = [&](const char* name) {
    return mesh::read_mesh(ict->dir + "/" + name + ".obj").positions;
  };
  const auto both = [&](const char* l, const char* r) {
    auto a = read(l);
    const auto b = read(r);
    for (std::size_t v = 0; v < a.size(); ++v) a[v] = a[v] + (b[v] - n[v]);
    return a;
  };
  const std::vector<std::vector<mesh::Vec3>> shapes{both("mouthSmile_L", "mouthSmile_R"),
                                                    both("browInnerUp_L", "browInnerUp_R")};
  auto frame = read("mouthSmile_L");
  const auto brow = read("browInnerUp_L");
  for (std::size_t v = 0; v < frame.size(); ++v) frame[v] = frame[v] + (brow[v] - n[v]);
  const auto groups = pipeline::vertex_regions(ict->atlas, t);
  const auto regions = t.regions();
  const auto fit = mesh::fit_blend(n, shapes, frame, groups, int(regions.size()), "left only");
  for (const char* r : {"cheek_l", "cheek_r", "forehead_l", "forehead_r"})
    REQUIRE_MESSAGE(t.region_id(r) >= 0, r);
  const auto weight = [&](const char* region, std::size_t e) {
    return fit.group_weights[std::size_t(t.region_id(region))][e];
  };
  MESSAGE("smile: cheek_l " << weight("cheek_l", 0) << ", cheek_r " << weight("cheek_r", 0)
                            << "; brows: forehead_l " << weight("forehead_l", 1) << ", forehead_r "
                            << weight("forehead_r", 1));
  CHECK(weight("cheek_l", 0) > 0.8);
  CHECK(weight("cheek_r", 0) < 0.2);
  CHECK(weight("forehead_l", 1) > 0.8);
  CHECK(weight("forehead_r", 1) < 0.2);
}
