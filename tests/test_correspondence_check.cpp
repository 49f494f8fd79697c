#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/mesh/align.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/correspondence_check.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "ict_neutral.hpp"
#include "test_support.hpp"

using namespace furrow;
using mesh::operator-;
using mesh::operator+;
using mesh::operator*;

namespace {

struct Worst {
  double area_ratio = 0, l2 = 0, opening = 0;
  std::size_t flipped = 0;
};

// The correspondence without its check (force), then the check's figures, printed.
mesh::CorrespondCheck measured(const mesh::Mesh& face, const std::vector<mesh::SurfacePoint>& at,
                               const std::string& what, mesh::CorrespondOptions o = {}) {
  const mesh::FaceTemplate& t = mesh::default_face_template();
  o.force = true;
  const auto c = mesh::correspond(face, t, at, what, o);
  const auto k = mesh::check_correspondence(c, t);
  Worst w;
  for (const auto& p : k.patches) {
    w.area_ratio = std::max(w.area_ratio, p.area_ratio);
    w.l2 = std::max(w.l2, p.l2_stretch);
    w.opening = std::max(w.opening, p.opening_share);
    w.flipped += p.flipped;
  }
  std::size_t wa = 0, wl = 0;
  for (std::size_t p = 0; p < k.patches.size(); ++p) {
    if (k.patches[p].area_ratio > k.patches[wa].area_ratio) wa = p;
    if (k.patches[p].l2_stretch > k.patches[wl].l2_stretch) wl = p;
  }
  MESSAGE(what << ": patches " << wa << " " << t.patches[wa].region << " / " << wl << " "
               << t.patches[wl].region << " vertices " << c.report.region_triangles
               << ": worst patch area ratio " << w.area_ratio << ", L2 stretch " << w.l2
               << ", opening share " << w.opening << "; flipped " << w.flipped << "; region "
               << k.region_area_ratio << (k.passed() ? " (passes)" : " (broken)"));
  for (const auto& p : k.problems) MESSAGE("  problem: " << p);
  for (const auto& p : k.warnings) MESSAGE("  warning: " << p);
  return k;
}

}  // namespace

TEST_CASE(
    "the correspondence check passes every shared face that corresponds, and faces made by "
    "deforming them") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const auto data = test::shared_data_dir();
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& neutral = ict_neutral->mesh;
  CHECK(measured(neutral, ict_neutral->landmarks, "ICT neutral").passed());
  // Every expression by the neutral's landmark indices: the same face deformed.
  for (const auto& f : std::filesystem::directory_iterator(ict)) {
    const std::string stem = f.path().stem().string();
    if (f.path().extension() != ".obj" || stem == "generic_neutral_mesh") continue;
    const mesh::Mesh e = mesh::read_mesh(f.path().string());
    const mesh::SurfaceLocator l(e);
    // A few expressions do not correspond by the neutral's indices at all (a derived point
    // snapped across the nose's gap, a wide-open jaw folding a forehead patch): refused before
    // any check, as they were before it.
    try {
      const bool passed =
          measured(e, mesh::place_on_surface(e, l, t, ict_neutral->truth, stem), stem).passed();
      CHECK_MESSAGE(passed, stem);
    } catch (const InputError& error) {
      MESSAGE(stem << ": refused before the check: " << std::string(error.what()).substr(0, 120));
    }
  }
  // identity000 with landmarks placed from the neutral, and stretched and bent copies of it.
  mesh::Mesh id0 = mesh::read_mesh(ict + "/identity000.obj");
  for (int variant = 0; variant < 3; ++variant) {
    mesh::Mesh face = id0;
    for (auto& p : face.positions) {
      if (variant == 1) p = {1.2 * p[0], 0.9 * p[1], p[2]};
      if (variant == 2) p = {p[0], p[1] + 0.004 * p[0] * p[0], p[2] - 0.01 * p[1] * p[1]};
    }
    const mesh::SurfaceLocator l(face);
    mesh::LandmarkTransferReport report;
    const auto set =
        mesh::transfer_landmarks(neutral, ict_neutral->landmarks, t, face, l, {}, {}, report);
    const std::string what = "identity000 variant " + std::to_string(variant);
    CHECK_MESSAGE(measured(face, mesh::place_on_surface(face, l, t, set, what), what).passed(),
                  what);
  }
  // Lee Perry-Smith and the MediaPipe face, placed from the neutral.
  for (const char* rel :
       {"leeperrysmith/LPSHead_head_quads_mcguire.obj", "mediapipe/canonical_face_model.obj"}) {
    const mesh::Mesh face = mesh::read_mesh((data / rel).string());
    const mesh::SurfaceLocator l(face);
    mesh::LandmarkTransferReport report;
    const auto set = mesh::transfer_landmarks(
        neutral, ict_neutral->landmarks, t, face, l,
        mesh::frontmost_start(ict_neutral->landmarks, *ict_neutral->locator, face), {}, report);
    CHECK_MESSAGE(measured(face, mesh::place_on_surface(face, l, t, set, rel), rel).passed(), rel);
  }
  // Jerry by its own landmark file.
  {
    const mesh::Mesh face = mesh::read_mesh((data / "jerry/bs_rest.obj").string());
    const mesh::SurfaceLocator l(face);
    const auto set =
        mesh::read_landmarks(std::string(FURROW_SOURCE_DIR) + "/examples/jerry.landmarks.json", t);
    CHECK(measured(face, mesh::place_on_surface(face, l, t, set, "Jerry"), "Jerry").passed());
  }
}

TEST_CASE(
    "inner-lip landmarks inside the mouth break the correspondence, and the check refuses it") {
  // The upper inner lip's points 2 mm behind the lips (on the mouth's inside): the lip patches
  // take in the mouth, and the result stays a valid, unfolded atlas that only the check finds.
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const mesh::Mesh& neutral = ict_neutral->mesh;
  const auto forward = mesh::face_forward(ict_neutral->landmarks, *ict_neutral->locator);
  auto at = ict_neutral->landmarks;
  for (std::size_t i = 0; i < t.vertices.size(); ++i)
    if (t.vertices[i].ibug68 >= 61 && t.vertices[i].ibug68 <= 63)
      at[i] = ict_neutral->locator->closest(at[i].position - 0.2 * forward);
  mesh::CorrespondOptions first;  // the first tracing, not traced again with the mouth cut
  first.cut_closed_openings = false;
  const auto k = measured(neutral, at, "upper inner lip 2 mm inside the mouth", first);
  CHECK_FALSE(k.passed());
  try {
    mesh::correspond(neutral, t, at, "broken.landmarks.json", first);
    FAIL("a broken correspondence passed");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find("broken.landmarks.json") != std::string::npos);
    CHECK(m.find("lips") != std::string::npos);
    CHECK(m.find("--force") != std::string::npos);
  }
  mesh::CorrespondOptions o = first;
  o.force = true;
  CHECK_FALSE(mesh::correspond(neutral, t, at, "kept", o).report.problems.empty());
  // By default the mouth bag behind the lips is cut away and the face traced again: the lip
  // points move onto the cut's edge and the result passes, close to the one from the right
  // landmarks.
  const auto cut = mesh::correspond(neutral, t, at, "cut");
  REQUIRE(cut.report.pockets_cut.size() >= 1);
  CHECK(cut.report.pockets_cut[0].first == "mouth");
  CHECK(cut.report.problems.empty());
  const auto right = mesh::correspond(neutral, t, ict_neutral->landmarks, "right");
  for (std::size_t i = 0; i < t.vertices.size(); ++i)
    if (t.vertices[i].ibug68 >= 61 && t.vertices[i].ibug68 <= 63) {
      const double d = mesh::length(cut.mesh.positions[cut.landmark_vertex[i]] -
                                    right.mesh.positions[right.landmark_vertex[i]]);
      MESSAGE(t.vertices[i].name << ": " << d << " from the right landmark");
      // The cut ends where the lips still see out, up to 2 mm behind their crease.
      CHECK(d < 0.2);
    }
}
