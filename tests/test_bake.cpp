#include <doctest/doctest.h>

#include <cmath>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/align.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "furrow/ops/gather.hpp"
#include "furrow/pipeline/gather_views.hpp"
#include "ict_neutral.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;
using mesh::operator-;
using mesh::operator+;
using mesh::operator*;

namespace {

mesh::Correspondence grid_correspondence(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                         bool sphere, const mesh::Vec3& centre, double radius) {
  const mesh::SurfaceLocator locator(face);
  std::vector<mesh::SurfacePoint> lm;
  for (const auto& v : t.vertices) {
    const double x = 2 * v.uv[0] - 1, y = 2 * v.uv[1] - 1;
    mesh::Vec3 p{x, y, 0};
    if (sphere) p = centre + radius * mesh::normalized({std::tan(x * 0.5), std::tan(y * 0.5), 1.0});
    lm.push_back(locator.closest(p));
  }
  return mesh::correspond(face, t, lm, "test face");
}

double angle_deg(const mesh::Vec3& a, const mesh::Vec3& b) {
  return std::acos(std::clamp(mesh::dot(mesh::normalized(a), mesh::normalized(b)), -1.0, 1.0)) *
         180 / M_PI;
}

}  // namespace

TEST_CASE(
    "a baked sphere's normals are within 0.1 degree of the truth, with mask, padding and regions") {
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(80, 2.0, centre);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(cap, t, true, centre, 2.0);
  mesh::BakeOptions o;
  o.size = 256;
  o.padding = 3;
  o.feather = 0.1;
  const auto b = mesh::bake(c, t, o, "cap");
  double worst = 0;
  std::size_t on = 0, padded = 0;
  for (int y = 0; y < o.size; ++y)
    for (int x = 0; x < o.size; ++x) {
      const mesh::Vec3 n{b.normal.get(x, y, 0), b.normal.get(x, y, 1), b.normal.get(x, y, 2)};
      if (b.support.get(x, y, 0) > 0) {
        ++on;
        const mesh::Vec3 p{b.position.get(x, y, 0), b.position.get(x, y, 1),
                           b.position.get(x, y, 2)};
        worst = std::max(worst, angle_deg(n, p - centre));
        CHECK(b.region_id.get(x, y, 0) >= 0);
        float sum = 0;
        for (const auto& w : b.region_weights) sum += w.get(x, y, 0);
        CHECK(sum == doctest::Approx(1).epsilon(1e-4));
      } else if (mesh::length(n) > 0.5) {
        ++padded;  // grown outward: a unit normal where there is no surface
        CHECK(mesh::length(n) == doctest::Approx(1).epsilon(1e-4));
      }
    }
  MESSAGE("sphere: worst normal error " << worst << " degrees over " << on << " texels, " << padded
                                        << " padded");
  CHECK(worst < 0.1);
  CHECK(on == b.covered);
  CHECK(padded > 0);
  // The atlas chart covers [0.1, 0.9]^2: 64% of the map.
  CHECK(double(on) / (256.0 * 256.0) == doctest::Approx(0.64).epsilon(0.02));
}

TEST_CASE("the transfer weight is zero on masked patches and ramps to one over the feather") {
  const mesh::Mesh plane = test::plane_grid(40);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(plane, t, false, {}, 1);
  mesh::BakeOptions o;
  o.size = 200;
  o.feather = 0.2;  // mesh units: 0.1 of the atlas
  const auto b = mesh::bake(c, t, o, "plane");
  // The masked pair is the lower left square of the chart: atlas [0.1, 0.5]^2.
  const auto at = [&](double u, double v) {
    return b.transfer.get(int(u * 200), int((1 - v) * 200), 0);
  };
  CHECK(at(0.3, 0.3) == doctest::Approx(0));
  CHECK(at(0.8, 0.8) == doctest::Approx(1));
  const float mid = at(0.55, 0.3);  // 0.05 atlas = 0.1 mesh units from the mask: half way
  CHECK(mid > 0.2f);
  CHECK(mid < 0.8f);
}

TEST_CASE("normals from a displacement map in the face's own UVs follow the displaced surface") {
  const mesh::Mesh plane = test::plane_grid(20);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(plane, t, false, {}, 1);
  // d(u, v) = 0.5 + 0.25 sin(2 pi 3 u): with scale s the surface is z = s (d - 0.5).
  map::Map disp(512, 512, 1);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x)
      disp.set(x, y, 0, float(0.5 + 0.25 * std::sin(2 * M_PI * 3 * (x + 0.5) / 512)));
  mesh::BakeOptions o;
  o.size = 128;
  o.space = mesh::BakeSpace::own_uvs;
  o.displacement = &disp;
  o.displacement_scale = 0.05;
  const auto b = mesh::bake(c, t, o, "plane");
  double worst = 0;
  for (int y = 20; y < 108; ++y)
    for (int x = 20; x < 108; ++x) {
      if (b.support.get(x, y, 0) == 0) continue;
      const double u = (x + 0.5) / 128;
      // z = s * 0.25 sin(6 pi u), x = 2u - 1: dz/dx = s * 0.25 * 6 pi cos(6 pi u) / 2.
      const double slope = 0.05 * 0.25 * 6 * M_PI * std::cos(6 * M_PI * u) / 2;
      worst = std::max(
          worst, angle_deg({b.normal.get(x, y, 0), b.normal.get(x, y, 1), b.normal.get(x, y, 2)},
                           {-slope, 0, 1}));
    }
  MESSAGE("displacement normals: worst error " << worst << " degrees");
  CHECK(worst < 0.5);
}

TEST_CASE("an atlas map resampled into the face's own UVs matches the own-UV bake") {
  const mesh::Mesh plane = test::plane_grid(30);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(plane, t, false, {}, 1);
  mesh::BakeOptions atlas;
  atlas.size = 256;
  const auto in_atlas = mesh::bake(c, t, atlas, "plane");
  const map::Map own = mesh::resample_to_own_uvs(c, in_atlas.position, 128, 2, "plane");
  mesh::BakeOptions own_o = atlas;
  own_o.size = 128;
  own_o.space = mesh::BakeSpace::own_uvs;
  const auto direct = mesh::bake(c, t, own_o, "plane");
  double worst = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      if (x > 0.15 * 128 && x < 0.85 * 128 && y > 0.15 * 128 && y < 0.85 * 128)  // inside the chart
        for (int k = 0; k < 3; ++k)
          worst =
              std::max(worst, double(std::abs(own.get(x, y, k) - direct.position.get(x, y, k))));
  CHECK(worst < 2.0 / 256);  // within a texel of the atlas map
  mesh::Mesh bare = test::plane_grid(4);
  bare.uvs.clear();
  bare.triangle_uvs.clear();
  const auto cb = mesh::correspond_by_uvs(
      bare, t, std::vector<mesh::Vec2>(bare.positions.size(), mesh::Vec2{0.5, 0.5}),
      std::vector<std::uint8_t>(bare.positions.size(), 1), "bare");
  CHECK_THROWS_AS(mesh::resample_to_own_uvs(cb, in_atlas.position, 64, 1, "bare"), InputError);
}

TEST_CASE("a resampling into the own UVs takes no tap from the chart next door in the atlas") {
  // Two squares of the face that the atlas packs edge to edge (u 0.1..0.5 and 0.5..0.9) and the
  // own UVs keep apart (0.05..0.45 and 0.55..0.95), the details' rotations on them a right angle
  // apart (none, and a quarter turn about z): near the shared atlas edge a plain bilinear sample
  // blends the two (an eighth of a turn). Every own texel must show its own normal turned by its
  // own square's rotation, on the host (per call and through the table) and on the device.
  mesh::Correspondence c;
  mesh::Mesh& m = c.mesh;
  const auto square = [&](double atlas_u0, double own_u0, double z) {
    const auto v0 = std::uint32_t(m.positions.size());
    for (const auto& [a, b] :
         std::vector<std::pair<double, double>>{{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
      m.positions.push_back({a, b, z});
      m.uvs.push_back({own_u0 + 0.4 * a, 0.1 + 0.8 * b});
      c.atlas_uv.push_back({atlas_u0 + 0.4 * a, 0.1 + 0.8 * b});
    }
    for (const mesh::Tri& tri : {mesh::Tri{v0, v0 + 1, v0 + 2}, mesh::Tri{v0, v0 + 2, v0 + 3}}) {
      m.triangles.push_back(tri);
      m.triangle_uvs.push_back(tri);
      c.triangle_patch.push_back(int(v0 / 4));
    }
  };
  square(0.1, 0.05, 0.0);
  square(0.5, 0.55, 5.0);
  c.in_atlas.assign(m.positions.size(), 1);
  c.input_vertices = m.positions.size();
  const int size = 64;
  const float h = float(std::sqrt(0.5));
  const std::array<float, 4> qa{0, 0, 0, 1}, qb{0, 0, h, h};
  const mesh::Vec3 own_n{0, 1, 0}, na{0, 1, 0}, nb{-1, 0, 0};  // own_n turned by qa and qb
  const auto atlas_b = mesh::bind_atlas(c, size, 0);
  map::Map rotation(size, size, 4);
  for (std::size_t k = 0; k < atlas_b.texel.size(); ++k) {
    const auto& q = c.triangle_patch[atlas_b.triangle[k]] == 0 ? qa : qb;
    for (std::size_t i = 0; i < 4; ++i) rotation.set(4 * std::size_t(atlas_b.texel[k]) + i, q[i]);
  }
  const auto own_b = mesh::bind_own_uvs(m, size, 0);
  const std::vector<mesh::Vec3> own_normals(m.positions.size(), own_n);
  const map::Map own_bake =
      mesh::normal_and_support(mesh::gather_normals(own_b, own_normals), mesh::coverage(own_b));
  map::Map per_call = mesh::resample_to_own_uvs(c, rotation, size, 0, "two squares");
  map::Map by_table = mesh::resample(mesh::bind_resample(c, size, size, size, 0), rotation);
  std::size_t covered = 0;  // own texels with a resampled rotation
  for (std::size_t i = 0; i < per_call.texel_count(); ++i)
    if (per_call.get(4 * i + 3) != 0.0f && own_bake.get(4 * i + 3) > 0.999f) ++covered;
  mesh::rotate_own_normals(per_call, own_bake);
  mesh::rotate_own_normals(by_table, own_bake);
  const ops::Target target(test::cpu_runtime());
  const ops::OwnFrame f = ops::own_uv_frame(
      target, pipeline::resample_view(mesh::bind_resample(c, size, size, size, 0)), rotation,
      pipeline::gather_view(own_b), pipeline::float_vectors(own_normals));
  std::size_t edge = 0;
  for (const map::Map* r : std::vector<const map::Map*>{&per_call, &by_table, &f.normal}) {
    double worst = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        if (!(r->get(x, y, 3) > 0.999f)) continue;
        const mesh::Vec3 n{r->get(x, y, 0), r->get(x, y, 1), r->get(x, y, 2)};
        const mesh::Vec3& want = (x + 0.5) / size < 0.5 ? na : nb;
        if (r == &per_call && std::abs((x + 0.5) / size - 0.45) < 1.5 / size) ++edge;
        worst = std::max(worst, mesh::length(n - want));
      }
    CHECK(worst < 1e-6);
  }
  CHECK(covered > std::size_t(size * size / 2));
  CHECK(edge > std::size_t(size / 2));  // the texels along square A's atlas edge were checked
}

TEST_CASE("a frame in the own UVs is the own normals where no detail turns them") {
  // Where the resampled rotation is none (zero: the atlas does not reach) or the identity, the
  // frame's normal is the own bake's texel bit for bit, support included, on the host and on
  // the device: a frame at weight 0 is the target's own shading (docs/method.md 4.2).
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(24, 2.0, centre);
  const int size = 64;
  const auto own_b = mesh::bind_own_uvs(cap, size, 2);
  const auto normals = mesh::vertex_normals(cap);
  const map::Map own =
      mesh::normal_and_support(mesh::gather_normals(own_b, normals), mesh::coverage(own_b));
  map::Map rotation(size, size, 4);
  for (std::size_t i = 0; i < rotation.texel_count(); ++i)
    if (i % 3 == 0) rotation.set(4 * i + 3, 1.0f);  // the identity on a third, none elsewhere
  const ops::Target target(test::cpu_runtime());
  map::Map host = rotation, dev = rotation, none;
  mesh::rotate_own_normals(host, own);
  const map::Map dev_own = ops::rotate_own_normals(target, dev, pipeline::gather_view(own_b),
                                                   pipeline::float_vectors(normals));
  ops::rotate_own_normals(target, none, pipeline::gather_view(own_b),
                          pipeline::float_vectors(normals));
  CHECK(test::max_abs_diff(host, own) == 0.0);
  CHECK(test::max_abs_diff(dev_own, own) < 1e-6);
  CHECK(test::max_abs_diff(dev, dev_own) == 0.0);
  CHECK(test::max_abs_diff(none, dev_own) == 0.0);
}

TEST_CASE("the shared faces bake in the atlas and in their own UVs") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const auto data = test::shared_data_dir();  // the other shared faces beside ICT-FaceKit
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& neutral = ict_neutral->mesh;
  const mesh::SurfaceLocator& locator = *ict_neutral->locator;
  const auto& points = ict_neutral->landmarks;
  const auto& c = ict_neutral->atlas;
  mesh::BakeOptions o;
  o.size = 256;
  const auto b = mesh::bake(c, t, o, "ICT neutral");
  CHECK(double(b.covered) / (256.0 * 256.0) > 0.5);
  // An expression of the same topology: the fast path, then the bake.
  const mesh::Mesh smile = mesh::read_mesh(ict + "/mouthSmile_L.obj");
  const auto cs = mesh::correspond_like(smile, c, "smile");
  CHECK(cs.report.flipped == 0);
  const auto bs = mesh::bake(cs, t, o, "smile");
  CHECK(bs.covered > b.covered * 9 / 10);

  // Lee Perry-Smith with its scanned displacement, in the atlas.
  const std::string lps_dir = (data / "leeperrysmith").string();
  const mesh::Mesh lps = mesh::read_mesh(lps_dir + "/LPSHead_head_quads_mcguire.obj");
  const mesh::SurfaceLocator lps_locator(lps);
  mesh::LandmarkTransferReport report;
  const auto set =
      mesh::transfer_landmarks(neutral, points, t, lps, lps_locator,
                               mesh::frontmost_start(points, locator, lps), {}, report);
  const auto cl =
      mesh::correspond(lps, t, mesh::place_on_surface(lps, lps_locator, t, set, "LPS"), "LPS");
  CHECK(cl.report.flipped == 0);
  const map::Map disp = map::read_image(lps_dir + "/Infinite-Level_02_Disp_NoSmoothUV-4096.jpg");
  o.displacement = &disp;
  o.displacement_scale = 0.3;
  const auto bl = mesh::bake(cl, t, o, "LPS");
  CHECK(double(bl.covered) / (256.0 * 256.0) > 0.5);

  // The MediaPipe face (coarse, its forehead cut short): landmarks, atlas, bake.
  const mesh::Mesh mp = mesh::read_mesh((data / "mediapipe/canonical_face_model.obj").string());
  const mesh::SurfaceLocator mp_locator(mp);
  const auto mp_set = mesh::transfer_landmarks(
      neutral, points, t, mp, mp_locator, mesh::frontmost_start(points, locator, mp), {}, report);
  const auto cm = mesh::correspond(
      mp, t, mesh::place_on_surface(mp, mp_locator, t, mp_set, "MediaPipe"), "MediaPipe");
  CHECK(cm.report.flipped == 0);
  // Its forehead ends below the temples: the border patches it does not reach are left out
  // (and reported), never an inner one, which would be an error.
  CHECK(cm.report.missing_patches.size() < 4);
  // face68's regions have a left and a right side: brow_l and brow_r are the brow's.
  for (std::size_t p : cm.report.missing_patches) CHECK(t.patches[p].region.rfind("brow_", 0) == 0);
  mesh::BakeOptions om;
  om.size = 256;
  CHECK(double(mesh::bake(cm, t, om, "MediaPipe").covered) / (256.0 * 256.0) > 0.5);

  // Jerry (an ogre: a human reference cannot place its landmarks) lays flat one-to-one as the
  // correspondence's first step does, and shares one topology across its blendshapes.
  {
    const mesh::Mesh jerry = mesh::read_mesh((data / "jerry/bs_rest.obj").string());
    bool conformal = false;
    const auto uv = mesh::flatten_disk(jerry, "Jerry", &conformal);
    std::size_t positive = 0, negative = 0;
    for (const auto& tri : jerry.triangles) {
      const auto &a = uv[tri[0]], &b = uv[tri[1]], &c = uv[tri[2]];
      ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0 ? positive : negative)++;
    }
    MESSAGE("Jerry flattened (" << std::string(conformal ? "conformal" : "mean value") << "): "
                                << positive << " triangles one way, " << negative << " the other");
    CHECK((positive == 0 || negative == 0));
    CHECK(mesh::read_mesh((data / "jerry/bs_smile.obj").string()).triangles == jerry.triangles);
  }

  // Jerry (a registered blendshape set with its own UVs) and the MediaPipe face, in their own UVs.
  for (const char* rel :
       {"jerry/bs_rest.obj", "jerry/bs_smile.obj", "mediapipe/canonical_face_model.obj"}) {
    const mesh::Mesh m = mesh::read_mesh((data / rel).string());
    mesh::Correspondence own;
    own.mesh = m;
    own.input_vertices = m.positions.size();
    own.triangle_patch.assign(m.triangles.size(), -1);
    mesh::BakeOptions oo;
    oo.size = 128;
    oo.space = mesh::BakeSpace::own_uvs;
    const auto bo = mesh::bake(own, t, oo, rel);
    CHECK_MESSAGE(bo.covered > 128 * 128 / 4, rel);
  }
}

TEST_CASE("a bound sphere gathers the bake's normals, weights and resampling as it moves") {
  // Bind the cap once, then move it (a squash and a twist): the gathers of its moved normals
  // give what corresponding and baking the moved cap gives, to the float weights' rounding.
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(40, 2.0, centre);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(cap, t, true, centre, 2.0);
  const int size = 128, own = 96, padding = 3;
  const auto atlas = mesh::bind_atlas(c, size, padding);
  const auto own_b = mesh::bind_own_uvs(cap, own, padding);
  const auto table = mesh::bind_resample(c, own, size, size, 2);
  CHECK(atlas.bytes() > 0);
  mesh::Mesh moved = cap;
  for (auto& p : moved.positions) {
    const double a = 0.3 * p[1];
    p = {std::cos(a) * p[0] - std::sin(a) * p[2], 0.8 * p[1],
         std::sin(a) * p[0] + std::cos(a) * p[2]};
  }
  mesh::BakeOptions o;
  o.size = size;
  o.padding = padding;
  o.feather = 0.1;
  // The fields of the cap at rest, as a take's frames share them (TransferSetup).
  const auto fields = mesh::vertex_fields(c, t, o.feather);
  o.fields = &fields;
  const auto moved_c = mesh::correspond_like(moved, c, "moved cap");
  const auto want = mesh::bake(moved_c, t, o, "moved cap");
  const auto normals = mesh::vertex_normals(moved);
  const map::Map got = mesh::gather_normals(atlas, mesh::working_normals(c, normals));
  const map::Map transfer = mesh::gather_field(atlas, fields.transfer);
  const map::Map support = mesh::coverage(atlas);
  double worst = 0, weight = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const mesh::Vec3 a{got.get(x, y, 0), got.get(x, y, 1), got.get(x, y, 2)},
          b{want.normal.get(x, y, 0), want.normal.get(x, y, 1), want.normal.get(x, y, 2)};
      CHECK(support.get(x, y, 0) == want.support.get(x, y, 0));
      if (mesh::length(b) > 0) worst = std::max(worst, angle_deg(a, b));
      weight =
          std::max(weight, double(std::abs(transfer.get(x, y, 0) - want.transfer.get(x, y, 0))));
    }
  MESSAGE("bound vs baked: normals within " << worst << " degrees, transfer within " << weight);
  CHECK(worst < 1e-4);
  CHECK(weight < 1e-6);
  // The own-UV bake and the resampling into the own UVs, the same way.
  mesh::BakeOptions oo = o;
  oo.size = own;
  const auto own_want = mesh::bake_own_uvs(moved, t, oo, "moved cap");
  const map::Map own_got = mesh::gather_normals(own_b, normals);
  const map::Map res_want = mesh::resample_to_own_uvs(moved_c, want.normal, own, 2, "moved cap");
  const map::Map res_got = mesh::resample(table, want.normal);
  double own_worst = 0, res_worst = 0;
  for (int y = 0; y < own; ++y)
    for (int x = 0; x < own; ++x) {
      const mesh::Vec3 a{own_got.get(x, y, 0), own_got.get(x, y, 1), own_got.get(x, y, 2)},
          b{own_want.normal.get(x, y, 0), own_want.normal.get(x, y, 1),
            own_want.normal.get(x, y, 2)};
      if (mesh::length(b) > 0) own_worst = std::max(own_worst, angle_deg(a, b));
      for (int k = 0; k < 3; ++k)
        res_worst =
            std::max(res_worst, double(std::abs(res_got.get(x, y, k) - res_want.get(x, y, k))));
    }
  CHECK(own_worst < 1e-4);
  CHECK(res_worst < 1e-6);
  // The tangent-space map of the moved cap through the binding, as rasterized.
  mesh::Mesh shaded = moved;
  shaded.normals = normals;
  shaded.triangle_normals = shaded.triangles;
  const auto tangents = mesh::mikktspace_tangents(shaded);
  const map::Map ts_want = mesh::tangent_space_map(shaded, tangents, own_want.normal,
                                                   mesh::GreenAxis::y_up, padding, "moved cap");
  const map::Map ts_got = mesh::tangent_space_map(shaded, tangents, own_want.normal,
                                                  mesh::GreenAxis::y_up, own_b, "moved cap");
  CHECK(test::max_abs_diff(ts_got, ts_want) < 1e-5);
}

TEST_CASE("the device's gathers give the host's: normals, the own-UV frame, tangent-space maps") {
  // ops/gather.hpp against its CPU references (mesh/texel_binding.hpp, mesh::tangent_space_map
  // with a binding), on a moved cap bound at rest, without padding and with three rounds.
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(40, 2.0, centre);
  const mesh::FaceTemplate t = test::grid_template();
  const auto c = grid_correspondence(cap, t, true, centre, 2.0);
  const ops::Target target(test::cpu_runtime());
  // The kernels build in float too, as on devices without double arithmetic.
  for (const char* k : {"gather_normals", "pad_round", "resample_taps", "rotate_own_normals",
                        "encode_tangent_space"})
    CHECK_NOTHROW(test::cpu_runtime().kernel("gather.cl", k, "-cl-std=CL1.2"));
  mesh::Mesh moved = cap;
  for (auto& p : moved.positions) {
    const double a = 0.3 * p[1];
    p = {std::cos(a) * p[0] - std::sin(a) * p[2], 0.8 * p[1],
         std::sin(a) * p[0] + std::cos(a) * p[2]};
  }
  const auto normals = mesh::vertex_normals(moved);
  const auto working = mesh::working_normals(c, normals);
  // The largest angle between two normal maps' texels, and whether both are zero at the same
  // texels (the background).
  const auto compare = [](const map::Map& a, const map::Map& b, bool& same_zeros) {
    double worst = 0;
    same_zeros = true;
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) {
        const mesh::Vec3 u{a.get(x, y, 0), a.get(x, y, 1), a.get(x, y, 2)},
            v{b.get(x, y, 0), b.get(x, y, 1), b.get(x, y, 2)};
        const bool zu = mesh::length(u) == 0, zv = mesh::length(v) == 0;
        same_zeros = same_zeros && zu == zv;
        if (!zu && !zv) worst = std::max(worst, angle_deg(u, v));
      }
    return worst;
  };
  for (int padding : {0, 3}) {
    CAPTURE(padding);
    const int size = 128, own = 96;
    const auto atlas = mesh::bind_atlas(c, size, padding);
    const auto own_b = mesh::bind_own_uvs(cap, own, padding);
    const auto table = mesh::bind_resample(c, own, size, size, padding);
    CHECK(atlas.pad.round.size() == std::size_t(padding) + 1);
    bool zeros = false;
    // The atlas's normals, 3 channels.
    const map::Map host = mesh::gather_normals(atlas, working);
    const map::Map dev =
        ops::gather_normals(target, pipeline::gather_view(atlas), pipeline::float_vectors(working));
    REQUIRE(dev.channels() == 3);
    const double atlas_deg = compare(dev, host, zeros);
    CHECK(zeros);
    CHECK(atlas_deg < 1e-4);
    // The own normals with their support.
    const map::Map host4 =
        mesh::normal_and_support(mesh::gather_normals(own_b, normals), mesh::coverage(own_b));
    const map::Map dev4 = ops::gather_normals(target, pipeline::gather_view(own_b),
                                              pipeline::float_vectors(normals), true);
    const double own_deg = compare(dev4, host4, zeros);
    CHECK(zeros);
    CHECK(own_deg < 1e-4);
    double support = 0;
    for (std::size_t i = 0; i < host4.texel_count(); ++i)
      support = std::max(support, double(std::abs(dev4.get(4 * i + 3) - host4.get(4 * i + 3))));
    CHECK(support == 0.0);
    // The frame in the own UVs: a rotation in the atlas (a quarter turn about a direction that
    // varies over the map, the identity off the atlas's support) resampled, and the own normals
    // turned by it (transfer_frame's host merge).
    map::Map atlas_q(size, size, 4);
    const map::Map atlas_support = mesh::coverage(atlas);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        std::array<double, 4> q{0, 0, 0, 1};
        if (atlas_support.get(x, y, 0) > 0) {
          const double a = 0.05 * x, b = 0.03 * y, s = std::sin(0.4 + 0.004 * x);
          const mesh::Vec3 axis =
              mesh::normalized({std::cos(a) * std::cos(b), std::sin(a), std::cos(a) * std::sin(b)});
          q = {s * axis[0], s * axis[1], s * axis[2], std::sqrt(1 - s * s)};
        }
        for (int k = 0; k < 4; ++k) atlas_q.set(x, y, k, float(q[std::size_t(k)]));
      }
    map::Map want = mesh::resample(table, atlas_q);
    mesh::rotate_own_normals(want, host4);
    const ops::OwnFrame f =
        ops::own_uv_frame(target, pipeline::resample_view(table), atlas_q,
                          pipeline::gather_view(own_b), pipeline::float_vectors(normals));
    CHECK(test::max_abs_diff(f.large_scale, dev4) == 0.0);
    const double frame_diff = test::max_abs_diff(f.normal, want);
    CHECK(frame_diff < 1e-5);
    // The tangent-space map of the moved cap, both green axes.
    mesh::Mesh shaded = moved;
    shaded.normals = normals;
    shaded.triangle_normals = shaded.triangles;
    const auto tangents = mesh::mikktspace_tangents(shaded);
    double ts_diff = 0;
    for (const auto green : {mesh::GreenAxis::y_up, mesh::GreenAxis::y_down}) {
      const map::Map ts_want =
          mesh::tangent_space_map(shaded, tangents, f.normal, green, own_b, "moved cap");
      const map::Map ts_got =
          pipeline::device_tangent_space_map(target, shaded, tangents, f.normal, green, own_b);
      ts_diff = std::max(ts_diff, test::max_abs_diff(ts_got, ts_want));
    }
    CHECK(ts_diff < 1e-5);
    // A cancelled take's frames in flight are written whole (pipeline::write_frame calls the
    // tangent-space map): the gathers are never cancelled half-way.
    if (padding == 3) {
      graph::CancelToken token;
      token.cancel();
      graph::Executor cancelled({&test::cpu_runtime()}, {0, 1, false, &token});
      const map::Map ts_cancelled = pipeline::device_tangent_space_map(
          cancelled, shaded, tangents, f.normal, mesh::GreenAxis::y_down, own_b);
      CHECK(test::max_abs_diff(ts_cancelled, mesh::tangent_space_map(shaded, tangents, f.normal,
                                                                     mesh::GreenAxis::y_down, own_b,
                                                                     "cap")) < 1e-5);
    }
    MESSAGE("device vs host gathers, padding " << padding << ": atlas " << atlas_deg << " deg, own "
                                               << own_deg << " deg, own-UV frame " << frame_diff
                                               << ", tangent space " << ts_diff);
  }
}
