#include <doctest/doctest.h>

#include <cmath>

#include "furrow/error.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"
#include "furrow/pipeline/preview.hpp"
#include "test_support.hpp"

using namespace furrow;

TEST_CASE("previews: shading follows the light, heat maps the angle, sheets fit their cells") {
  // A normal facing the light is brighter than one turned away; no support is background.
  map::Map n(2, 1, 4);
  const mesh::Vec3 light = mesh::normalized({-0.35, 0.45, 1.0});
  for (int c = 0; c < 3; ++c) n.set(0, 0, c, float(light[std::size_t(c)]));
  n.set(0, 0, 3, 1.0f);
  n.set(1, 0, 2, -1.0f);  // faces away, but also off the surface
  const auto shaded = pipeline::shade_normals(n);
  CHECK(shaded.get(0, 0, 0) == doctest::Approx(1.0f));
  CHECK(shaded.get(1, 0, 0) < 0.2f);
  CHECK_THROWS_AS(pipeline::shade_normals(map::Map(1, 1, 1)), InputError);

  // A quaternion of a known angle: 0 black, the top of the ramp pale yellow, half way between.
  map::Map q(3, 1, 4);
  const double half[3] = {0.0, 5.0, 10.0};  // degrees of rotation: 0, 10, 20
  for (int x = 0; x < 3; ++x) {
    const double a = half[x] * 3.14159265358979 / 180;
    q.set(x, 0, 0, float(std::sin(a)));
    q.set(x, 0, 3, float(std::cos(a)));
  }
  const auto heat = pipeline::angle_heat(q, 20.0f);
  CHECK(heat.get(0, 0, 0) < 0.01f);
  CHECK(heat.get(2, 0, 1) > 0.99f);  // inferno's top: (0.988, 0.998, 0.645)
  CHECK(heat.get(1, 0, 0) > heat.get(0, 0, 0));
  CHECK(heat.get(1, 0, 0) < heat.get(2, 0, 0));
  const std::vector<const map::Map*> maps{&q};
  CHECK(pipeline::angle_percentile(maps, 100, 1) == doctest::Approx(20.0).epsilon(1e-4));
  CHECK(pipeline::angle_percentile(maps, 0, 1) == doctest::Approx(0.0));
  CHECK_THROWS_AS(pipeline::angle_heat(map::Map(1, 1, 2), 1.0f), InputError);
  // The same rotations as logs (what the transfer holds) give the same heat and percentiles.
  const map::Map logs = ops::log_map(q);
  const auto log_heat = pipeline::angle_heat(logs, 20.0f);
  CHECK(test::max_abs_diff(log_heat, heat) < 1e-4);
  const std::vector<const map::Map*> log_maps{&logs};
  CHECK(pipeline::angle_percentile(log_maps, 100, 1) == doctest::Approx(20.0).epsilon(1e-4));

  // Two rows of 32-pixel cells; a strip keeps its aspect (its row is shorter).
  const map::Map wide = pipeline::heat_legend(64, 8);
  const auto sheet = pipeline::contact_sheet(
      {{{&shaded, "a\ntwo lines"}, {&heat, "b"}}, {{&wide, "legend"}}}, 32, "title");
  CHECK(sheet.channels() == 3);
  CHECK(sheet.width() == 8 + 2 * (32 + 8));
  const int line = 7 * 2 + 4;
  CHECK(sheet.height() == (line + 8) + 8 + (2 * line + 2 + 16 + 8) + (line + 2 + 4 + 8));
  CHECK_THROWS_AS(pipeline::contact_sheet({}, 4), InputError);
}
