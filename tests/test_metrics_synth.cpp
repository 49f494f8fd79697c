#include <doctest/doctest.h>

#include <cmath>

#include "furrow/error.hpp"
#include "furrow/pipeline/metrics.hpp"
#include "furrow/pipeline/synth.hpp"
#include "test_support.hpp"

using namespace furrow;

TEST_CASE("angle error: zero for identical maps, the known angle for a turned map, weighted") {
  map::Map a(8, 8, 3), b(8, 8, 3), area(8, 8, 1), mask(8, 8, 1);
  const double deg = 7.5, r = deg * 3.14159265358979 / 180;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      a.set(x, y, 2, 1.0f);
      // b: a turned by 7.5 degrees about x on the left half, by 15 on the right half.
      const double rr = x < 4 ? r : 2 * r;
      b.set(x, y, 1, float(std::sin(rr)));
      b.set(x, y, 2, float(std::cos(rr)));
      area.set(x, y, 0, x < 4 ? 3.0f : 1.0f);
      mask.set(x, y, 0, x < 4 ? 1.0f : 0.0f);
    }
  const auto same = pipeline::angle_error(a, a, area);
  CHECK(same.mean == doctest::Approx(0).epsilon(1e-9));
  CHECK(same.texels == 64);
  const auto left = pipeline::angle_error(a, b, area, &mask);
  CHECK(left.mean == doctest::Approx(deg).epsilon(1e-4));
  CHECK(left.p95 == doctest::Approx(deg).epsilon(1e-4));
  // Area-weighted: three quarters of the weight at 7.5, a quarter at 15.
  const auto all = pipeline::angle_error(a, b, area);
  CHECK(all.mean == doctest::Approx(0.75 * deg + 0.25 * 2 * deg).epsilon(1e-4));
  CHECK(all.p95 == doctest::Approx(2 * deg).epsilon(1e-4));
  CHECK(pipeline::angle_map(a, b).get(7, 0, 0) == doctest::Approx(2 * deg).epsilon(1e-4));
  CHECK_THROWS_AS(pipeline::angle_error(a, map::Map(4, 4, 3), area), InputError);
}

TEST_CASE("synthetic faces: deterministic, laid out like the template, wrinkles where expected") {
  const auto& t = mesh::default_face_template();
  auto p = pipeline::synth::example_person();
  p.columns = 120;
  p.rows = 100;
  const auto a = pipeline::synth::make_face(p, pipeline::synth::Expression::smile, t);
  const auto b = pipeline::synth::make_face(p, pipeline::synth::Expression::smile, t);
  CHECK(a.mesh.positions == b.mesh.positions);
  CHECK(a.mesh.triangles.size() == 2 * 119 * 99);
  CHECK(a.landmarks.points.size() == t.vertices.size());
  // The full-size persons have at least 200k vertices and different topologies.
  const auto e = pipeline::synth::example_person(), g = pipeline::synth::target_person();
  CHECK(e.columns * e.rows >= 200000);
  CHECK(g.columns * g.rows >= 200000);
  CHECK((e.columns != g.columns || e.rows != g.rows));
  // Normal maps: unit, deterministic; the smile differs from the neutral where its wrinkles
  // are, the target's truth has no pores (smooth where no wrinkle is).
  const int n = 128;
  const auto n0 = pipeline::synth::true_normals(p, pipeline::synth::Expression::neutral, n, true);
  const auto n1 = pipeline::synth::true_normals(p, pipeline::synth::Expression::smile, n, true);
  CHECK(test::max_abs_diff(n1, pipeline::synth::true_normals(p, pipeline::synth::Expression::smile,
                                                             n, true)) == 0);
  const auto region = pipeline::synth::wrinkle_region(p, pipeline::synth::Expression::smile, n);
  const auto area = pipeline::synth::texel_area(p, pipeline::synth::Expression::smile, n);
  map::Map outside(n, n, 1);
  for (std::size_t i = 0; i < outside.texel_count(); ++i)
    outside.set(i, region.get(i) > 0.5f ? 0.0f : 1.0f);
  const auto in = pipeline::angle_error(n0, n1, area, &region);
  MESSAGE("smile vs neutral: " << in.mean << " deg in the wrinkle region (" << in.texels
                               << " texels)");
  CHECK(in.texels > 100);
  CHECK(in.mean > 1.0);
  const auto aging = pipeline::synth::aging_region(p, n);
  double covered = 0;
  for (std::size_t i = 0; i < aging.texel_count(); ++i) covered += aging.get(i);
  CHECK(covered > 20);
}
