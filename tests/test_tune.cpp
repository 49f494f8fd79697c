// pipeline/tune.hpp: the search measures real kernels, checks every candidate against the CPU
// reference and keeps only accepted ones; numerics candidates are held to their bounds. Times
// are measured but never asserted.
#include <doctest/doctest.h>

#include "furrow/graph/executor.hpp"
#include "furrow/pipeline/tune.hpp"
#include "test_support.hpp"

namespace ops = furrow::ops;
namespace pipeline = furrow::pipeline;
namespace fmap = furrow::map;

namespace {
furrow::graph::Executor& executor() {
  static furrow::graph::Executor ex({&furrow::test::cpu_runtime()});
  return ex;
}
}  // namespace

TEST_CASE("tune's space follows the device's work-group limit and the map size") {
  const auto s = pipeline::tune_space(64, 512, false);
  CHECK(s.tile_sizes == std::vector<int>{256, 512});
  CHECK(s.work_group_sizes == std::vector<int>{0, 16, 32, 64});
  CHECK(s.texels_per_item == std::vector<int>{1, 2, 4, 8, 16});
  REQUIRE(s.numerics.size() == 1);
  CHECK(s.schedule_count() == 2 * 4 * 5);
  CHECK(pipeline::tune_space(1024, 512, true).numerics.size() == 6);
}

TEST_CASE(
    "an exhaustive tune checks every schedule against the reference and keeps an accepted one") {
  pipeline::TuneSpace space;
  space.tile_sizes = {64, 128};
  space.work_group_sizes = {0, 16};
  space.texels_per_item = {1, 16};
  space.numerics = {ops::Numerics{}};
  pipeline::TuneOptions o;
  o.map_size = 128;
  o.repeats = 1;
  o.exhaustive = true;
  int seen = 0;
  const auto r =
      pipeline::tune(executor(), space, o, [&](const pipeline::TuneCandidate&) { ++seen; });
  CHECK(r.tried.size() == 1 + space.schedule_count());  // the built-in one, then the grid
  CHECK(seen == int(r.tried.size()));
  for (const auto& c : r.tried) {
    CAPTURE(c.schedule.tile_size);
    CAPTURE(c.schedule.work_group_size);
    CAPTURE(c.schedule.texels_per_item);
    CHECK(c.accepted);
    CHECK(c.schedule_error_max < pipeline::TuneBounds{}.schedule_float_max);
    CHECK(c.median_ms > 0);
  }
  CHECK(r.best.accepted);
  CHECK(r.best.median_ms <= r.built_in.median_ms);
}

TEST_CASE("a schedule the op refuses is rejected with its reason, not fatal") {
  pipeline::TuneSpace space;
  space.tile_sizes = {8};  // under validate()'s 16
  space.work_group_sizes = {16};
  space.texels_per_item = {4};
  space.numerics = {ops::Numerics{}};
  pipeline::TuneOptions o;
  o.map_size = 64;
  o.repeats = 1;
  o.exhaustive = true;
  const auto r = pipeline::tune(executor(), space, o);
  REQUIRE(r.tried.size() == 2);
  CHECK_FALSE(r.tried[1].accepted);
  CHECK(r.tried[1].rejected_because.find("tile size 8") != std::string::npos);
  CHECK(r.best.schedule.tile_size == ops::Schedule{}.tile_size);  // the built-in one stays
}

TEST_CASE("numerics candidates are measured against the exact reference and held to the bounds") {
  // At 256 texels the default sigmas are 0.5, 1 and 4: box5 is far from the Gaussian there (its
  // bound holds from sigma 8 up), so every box5 candidate must be rejected; auto runs direct at
  // these sigmas and half storage stays within its rounding.
  pipeline::TuneSpace space;
  space.tile_sizes = {256};
  space.work_group_sizes = {64};
  space.texels_per_item = {4};
  space.numerics = pipeline::tune_space(1024, 256, true).numerics;
  pipeline::TuneOptions o;
  o.map_size = 256;
  o.repeats = 1;
  o.exhaustive = true;
  const auto r = pipeline::tune(executor(), space, o);
  const pipeline::TuneBounds bounds;
  int half = 0, box = 0;
  for (const auto& c : r.tried) {
    CAPTURE(std::string(fmap::to_string(c.numerics.storage)));
    CAPTURE(std::string(ops::to_string(c.numerics.blur)));
    if (c.numerics.blur == ops::BlurAlgorithm::box5) {
      ++box;
      CHECK_FALSE(c.accepted);
      CHECK(c.numerics_error_inner > bounds.numerics_inner_p999);
      CHECK(c.rejected_because.find("accuracy bound") != std::string::npos);
      continue;
    }
    CHECK(c.accepted);
    if (c.numerics.storage == fmap::Precision::f16) {
      ++half;
      CHECK(c.schedule_error_max > 0);  // half rounding shows, within its bound
      CHECK(c.schedule_error_max <= bounds.schedule_half_max);
      CHECK(c.numerics_error_inner > 0);
    }
  }
  CHECK(half == 2);
  CHECK(box == 2);
  CHECK(r.best.numerics.blur != ops::BlurAlgorithm::box5);
}
