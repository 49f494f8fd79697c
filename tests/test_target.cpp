#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <random>

#include "furrow/error.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/extract.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

namespace {

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

map::Map random_normals(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  map::Map m(w, h, 3);
  for (std::size_t i = 0; i < m.value_count(); ++i)
    m.f32()[i] = g(rng) + (i % 3 == 2 ? 3.0f : 0.0f);
  return m;
}

bool same_bytes(const map::Map& a, const map::Map& b) {
  return a.byte_size() == b.byte_size() && std::memcmp(a.data(), b.data(), a.byte_size()) == 0;
}

}  // namespace

TEST_CASE("a tile larger than the memory budget is retried once with half-size tiles") {
  const auto in = ops::supported_normals(random_normals(64, 64, 1)).map;
  ops::Schedule sc;
  sc.tile_size = 64;  // one tile needs about 196 KB, a 32-texel tile about 70 KB
  graph::Executor small({&runtime()}, {100 * 1024});
  const map::Map out = ops::blur(small, in, 1.0f, true, {}, sc);
  CHECK(small.totals().peak_device_bytes.at(0) <= 100 * 1024);
  CHECK(same_bytes(out, ops::blur(runtime(), in, 1.0f, true, {}, sc)));
}

TEST_CASE("a budget too small even for half-size tiles is reported clearly") {
  const auto in = ops::supported_normals(random_normals(64, 64, 2)).map;
  ops::Schedule sc;
  sc.tile_size = 64;
  graph::Executor tiny({&runtime()}, {1024});
  CHECK_THROWS_WITH_AS(ops::blur(tiny, in, 1.0f, true, {}, sc),
                       doctest::Contains("raise --memory-budget"), DeviceError);
}

TEST_CASE("an extraction under a budget smaller than one map gives the same maps as without") {
  const map::Map neutral = random_normals(128, 96, 3), expression = random_normals(128, 96, 4);
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.0f, 4.0f};
  opt.schedule.tile_size = 32;
  const std::size_t map_bytes = 128 * 96 * 16;
  graph::Executor budgeted({&runtime()}, {map_bytes / 2});
  graph::Executor free_run({&runtime()});
  auto run = [&](graph::Executor& ex) {
    return pipeline::extract_expression(ex, pipeline::build_scales(ex, neutral, nullptr, opt),
                                        pipeline::build_scales(ex, expression, nullptr, opt), opt);
  };
  const auto a = run(budgeted), b = run(free_run);
  CHECK(budgeted.totals().peak_device_bytes.at(0) <= map_bytes / 2);
  CHECK(budgeted.totals().max_groups_in_flight >= 2);
  for (std::size_t s = 0; s < 3; ++s) {
    CHECK(same_bytes(a.details[s], b.details[s]));
    CHECK(same_bytes(a.frames[s], b.frames[s]));
  }
}

TEST_CASE("separate upload, compute and download queues give the same bytes as one queue") {
  const auto devices = opencl::list_devices();
  const auto& cpu = devices[std::size_t(opencl::select_device(devices, "cpu"))];
  opencl::Runtime one(cpu, "", 0), three(cpu, "", 1);
  CHECK_FALSE(one.separate_queues());
  CHECK(three.separate_queues());
  const auto in = ops::supported_normals(random_normals(70, 50, 7)).map;
  ops::Schedule sc;
  sc.tile_size = 32;
  graph::Executor a({&one}), b({&three}, {0, 0, true});
  CHECK(same_bytes(ops::blur(a, in, 2.0f, true, {}, sc), ops::blur(b, in, 2.0f, true, {}, sc)));
  bool upload = false, download = false;
  for (const auto& e : b.totals().trace) {
    upload = upload || e.track == "device 0 upload";
    download = download || e.track == "device 0 download";
  }
  CHECK(upload);
  CHECK(download);
}

// Run by ctest with POCL_DEVICES="pthread pthread" (tests/CMakeLists.txt).
TEST_CASE("two devices give the same blur and details as one") {
  const auto cpus = test::two_cpu_devices();
  if (cpus.empty()) return;
  opencl::Runtime a(cpus[0], ""), b(cpus[1], "");
  const map::Map neutral = random_normals(96, 80, 11), expression = random_normals(96, 80, 12);
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.5f};
  opt.schedule.tile_size = 16;
  graph::Executor one({&a}), two({&a, &b});
  auto run = [&](graph::Executor& ex) {
    return pipeline::extract_expression(ex, pipeline::build_scales(ex, neutral, nullptr, opt),
                                        pipeline::build_scales(ex, expression, nullptr, opt), opt);
  };
  const auto x = run(one), y = run(two);
  CHECK(two.totals().groups_per_device.at(1) > 0);
  for (std::size_t s = 0; s < 2; ++s) {
    CHECK(same_bytes(x.details[s], y.details[s]));
    CHECK(same_bytes(x.frames[s], y.frames[s]));
  }
}
