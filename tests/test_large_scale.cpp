#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/mesh/large_scale.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/large_scale.hpp"
#include "mesh_fixtures.hpp"

using namespace furrow;
using mesh::Vec3;

namespace {

// The amplitude of z ~ sin(k x) over the vertices well inside the grid (|x|, |y| < 0.5), by
// projection on the sine.
double sine_amplitude(const std::vector<Vec3>& p, double k) {
  double num = 0, den = 0;
  for (const auto& v : p) {
    if (std::fabs(v[0]) > 0.5 || std::fabs(v[1]) > 0.5) continue;
    num += v[2] * std::sin(k * v[0]);
    den += std::sin(k * v[0]) * std::sin(k * v[0]);
  }
  return num / den;
}

}  // namespace

TEST_CASE("diffusing for sigma^2 / 2 damps a sine like a Gaussian of sigma") {
  mesh::Mesh plane = test::plane_grid(80);  // spacing 0.025
  const double k = 2 * M_PI / 0.25, sigma = 0.04;
  for (auto& p : plane.positions) p[2] = 0.002 * std::sin(k * p[0]);
  const mesh::LargeScaleFilter L(plane, mesh::diffusion_time(sigma), 8, "the plane");
  CHECK(L.time() == doctest::Approx(sigma * sigma / 2));
  CHECK(L.steps() == 8);
  const auto after = L.apply(plane.positions, "the plane");
  // A Gaussian of sigma keeps exp(-sigma^2 k^2 / 2) = 0.60 of the sine; eight implicit steps of
  // the grid's Laplacian keep a little more (0.62).
  const double kept = sine_amplitude(after, k) / 0.002;
  CHECK(kept > 0.55);
  CHECK(kept < 0.68);
  // A wave four times as long is nearly kept, one a quarter as long (2.5 vertices a wavelength)
  // nearly gone: eight implicit steps keep 0.026 of it, where the Gaussian would keep nothing.
  mesh::Mesh waves = plane;
  for (auto& p : waves.positions) p[2] = 0.002 * std::sin(k / 4 * p[0]);
  CHECK(sine_amplitude(L.apply(waves.positions, "long"), k / 4) / 0.002 > 0.95);
  for (auto& p : waves.positions) p[2] = 0.002 * std::sin(k * 4 * p[0]);
  CHECK(std::fabs(sine_amplitude(L.apply(waves.positions, "short"), k * 4)) / 0.002 < 0.05);
}

TEST_CASE("the large-scale filter is one linear operator: registered shapes stay registered") {
  mesh::Mesh base = test::plane_grid(30);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  std::vector<Vec3> a = base.positions, b = base.positions, sum = base.positions;
  for (std::size_t v = 0; v < a.size(); ++v) {
    a[v][2] = noise(rng);
    b[v] = {b[v][0] + noise(rng), b[v][1] + 0.3 * b[v][0], noise(rng)};
    for (int c = 0; c < 3; ++c)
      sum[v][std::size_t(c)] = a[v][std::size_t(c)] + b[v][std::size_t(c)];
  }
  const mesh::LargeScaleFilter L(base, 1e-3, 4, "the base");
  const auto la = L.apply(a, "a"), lb = L.apply(b, "b"), ls = L.apply(sum, "a + b");
  double worst = 0;
  for (std::size_t v = 0; v < a.size(); ++v)
    for (int c = 0; c < 3; ++c)
      worst = std::max(
          worst, std::fabs(ls[v][std::size_t(c)] - la[v][std::size_t(c)] - lb[v][std::size_t(c)]));
  CHECK(worst < 1e-9);
  // A plane stays in its plane (its normal direction has nothing to diffuse), border included.
  const auto flat = L.apply(base.positions, "the flat base");
  for (const auto& p : flat) CHECK(std::fabs(p[2]) < 1e-12);
}

TEST_CASE("the free border is smoothed too, not held") {
  mesh::Mesh plane = test::plane_grid(40);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  for (auto& p : plane.positions) p[2] = noise(rng);
  const mesh::LargeScaleFilter L(plane, 2e-3, 4, "the plane");
  const auto after = L.apply(plane.positions, "the plane");
  double before_rms = 0, after_rms = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < after.size(); ++v) {
    const auto& p = plane.positions[v];
    if (std::fabs(std::fabs(p[0]) - 1) > 1e-9 && std::fabs(std::fabs(p[1]) - 1) > 1e-9) continue;
    before_rms += p[2] * p[2];
    after_rms += after[v][2] * after[v][2];
    ++n;
  }
  REQUIRE(n > 100);
  // (Border vertices have half the neighbours: they keep a little more than the interior.)
  CHECK(std::sqrt(after_rms / double(n)) < 0.4 * std::sqrt(before_rms / double(n)));
  // What the smoothing removed shows in the normals.
  const auto change = mesh::normal_change(plane, after);
  CHECK(change.mean_degrees > 3);
  CHECK(change.p95_degrees >= change.mean_degrees);
  const auto none = mesh::normal_change(plane, plane.positions);
  CHECK(none.mean_degrees < 1e-5);
}

TEST_CASE("the large-scale filter refuses bad times, steps and shapes of another topology") {
  const mesh::Mesh plane = test::plane_grid(4);
  CHECK_THROWS_AS(mesh::LargeScaleFilter(plane, 0.0, 4, "p"), InputError);
  CHECK_THROWS_AS(mesh::LargeScaleFilter(plane, std::nan(""), 4, "p"), InputError);
  CHECK_THROWS_AS(mesh::LargeScaleFilter(plane, 1e-3, 0, "p"), InputError);
  mesh::Mesh empty;
  empty.positions = {{0, 0, 0}, {1, 0, 0}};
  CHECK_THROWS_WITH_AS(mesh::LargeScaleFilter(empty, 1e-3, 4, "the points"),
                       doctest::Contains("the points"), InputError);
  const mesh::LargeScaleFilter L(plane, 1e-3, 4, "p");
  CHECK_THROWS_WITH_AS(L.apply({{0, 0, 0}}, "the other face"), doctest::Contains("the other face"),
                       InputError);
}

TEST_CASE("split_examples smooths examples that carry detail in their geometry, not coarse ones") {
  // A gently curved face (a cap) as the coarse meshes, and the same with ripples of a few
  // spacings as the detailed ones; the coarsest detail scale two spacings.
  mesh::Vec3 centre;
  const mesh::Mesh cap = test::sphere_cap(40, 3.0, centre);
  mesh::Mesh rippled = cap, rippled_expr = cap;
  for (std::size_t v = 0; v < cap.positions.size(); ++v) {
    const auto& p = cap.positions[v];
    const double r = 0.004 * std::sin(p[0] * 22) * std::sin(p[1] * 19);
    rippled.positions[v] = {p[0], p[1], p[2] + r};
    rippled_expr.positions[v] = {p[0], p[1] + 0.01, p[2] + 1.5 * r};
  }
  mesh::Mesh cap_expr = cap;
  for (auto& p : cap_expr.positions) p[1] += 0.01;
  // The face: the vertices away from the free border (which the diffusion curls a little).
  mesh::Correspondence face;
  face.input_vertices = cap.positions.size();
  const mesh::Mesh grid = test::plane_grid(40);  // held: a reference into a temporary dangles
  for (std::size_t v = 0; v < cap.positions.size(); ++v) {
    face.input_vertex.push_back(std::int64_t(v));
    const auto& p = grid.positions[v];
    face.in_atlas.push_back(std::fabs(p[0]) < 0.8 && std::fabs(p[1]) < 0.8 ? 1 : 0);
  }
  const mesh::Correspondence& whole = face;
  const double sigma = 0.1;
  pipeline::LargeScaleOptions o;
  std::vector<std::string> log;
  const auto coarse = pipeline::split_examples(cap, whole, {"up"}, {cap_expr}, sigma, o,
                                               [&](const std::string& l) { log.push_back(l); });
  CHECK(!coarse.record.split());
  CHECK(coarse.expressions[0].positions == cap_expr.positions);  // as given
  CHECK(log.size() == 4);  // the measure, the neutral and 'up', the decision
  const auto dense = pipeline::split_examples(rippled, whole, {"up"}, {rippled_expr}, sigma, o);
  REQUIRE(dense.record.split());
  CHECK(dense.record.time == doctest::Approx(sigma * sigma / 2));
  REQUIRE(dense.removed.size() == 2);
  CHECK(dense.removed[1].p95_degrees > o.bound_degrees);
  // The ripples are gone from the large scale (it is the cap's, which the diffusion shrinks by
  // t 2 / R), the expression's motion stays.
  const auto cap_large = mesh::LargeScaleFilter(cap, dense.record.time, o.steps, "the cap")
                             .apply(cap.positions, "the cap");
  double worst = 0, moved = 0;
  for (std::size_t v = 0; v < cap.positions.size(); ++v) {
    const auto& p = cap.positions[v];
    if (std::fabs(p[0]) > 0.5 || std::fabs(p[1]) > 0.5) continue;
    worst = std::max(worst, std::fabs(dense.neutral.positions[v][2] - cap_large[v][2]));
    moved += (dense.expressions[0].positions[v][1] - dense.neutral.positions[v][1]);
  }
  CHECK(worst < 0.0008);  // of ripples 0.004 deep
  CHECK(moved > 0);
  // `smooth` always smooths, `off` never; a detail file's record makes the same shapes again.
  o.mode = pipeline::LargeScaleMode::smooth;
  CHECK(pipeline::split_examples(cap, whole, {"up"}, {cap_expr}, sigma, o).record.split());
  o.mode = pipeline::LargeScaleMode::off;
  CHECK(!pipeline::split_examples(rippled, whole, {"up"}, {rippled_expr}, sigma, o).record.split());
  const auto again = pipeline::replay_large_scale(
      pipeline::LargeScaleRecord::parse(dense.record.attribute(), "d.exr"), rippled, {"up"},
      {rippled_expr}, "d.exr");
  double replay_diff = 0;
  for (std::size_t v = 0; v < cap.positions.size(); ++v)
    for (int c = 0; c < 3; ++c)
      replay_diff =
          std::max(replay_diff, std::fabs(again.expressions[0].positions[v][std::size_t(c)] -
                                          dense.expressions[0].positions[v][std::size_t(c)]));
  CHECK(replay_diff < 1e-9);
  // Coarse meshes given must be of the neutral's topology.
  CHECK_THROWS_WITH_AS(pipeline::given_large_scale(cap, cap, {"up"}, {test::plane_grid(3)}),
                       doctest::Contains("'up'"), InputError);
}

TEST_CASE(
    "the neutral's details scale by the inverse of the expression's stretch, held to [0, 2]") {
  // Bakes of a plane: the expression's skin stretched 4 times along x in the left half and
  // compressed 16 times in the right; off the surface in the last row.
  const int w = 16, h = 8;
  mesh::BakedMaps n, e;
  n.position = map::Map(w, h, 3);
  e.position = map::Map(w, h, 3);
  n.support = map::Map(w, h, 1);
  e.support = map::Map(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      n.position.set(x, y, 0, float(x));
      n.position.set(x, y, 1, float(y));
      e.position.set(x, y, 0, x < 8 ? 4.0f * x : 28.0f + (x - 7) / 16.0f);
      e.position.set(x, y, 1, float(y));
      n.support.set(x, y, 0, 1.0f);
      e.support.set(x, y, 0, y < h - 1 ? 1.0f : 0.0f);
    }
  const map::Map f = pipeline::neutral_detail_scale(n, e);
  CHECK(f.get(2, 2, 0) == doctest::Approx(0.5));   // stretched 4 times: half the angle
  CHECK(f.get(12, 2, 0) == doctest::Approx(2.0));  // compressed 16 times: held at twice
  CHECK(f.get(2, h - 1, 0) == 1.0f);               // off the expression's surface: as it is
  const map::Map same = pipeline::neutral_detail_scale(n, n);
  for (std::size_t k = 0; k < same.texel_count(); ++k) CHECK(same.get(k) == doctest::Approx(1.0));
}
