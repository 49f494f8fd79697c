// Device failures on purpose (opencl/fault_injection.hpp): the retries the README promises
// happen, and every other failure is a device error.
#include <doctest/doctest.h>

#include <random>
#include <string>

#include "furrow/error.hpp"
#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

// No fault after the test, whatever it did.
struct FaultsFor {
  explicit FaultsFor(const std::string& spec) { opencl::set_faults(spec); }
  ~FaultsFor() { opencl::set_faults(""); }
};

map::Map noise(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  map::Map m(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) m.set(x, y, c, u(rng));
      m.set(x, y, 3, 1.f);
    }
  return m;
}

const opencl::DeviceInfo& cpu() {
  static const auto devices = opencl::list_devices();
  return devices[std::size_t(opencl::select_device(devices, "cpu"))];
}

}  // namespace

TEST_CASE("FURROW_FAULTS: alloc:N, build:N and launch:N, anything else is a usage error") {
  for (const char* bad : {"alloc", "alloc:0", "alloc:-1", "free:2", "launch:x", "build:2x",
                          "launch:+", "alloc:1++"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(opencl::set_faults(bad), UsageError);
  }
  FaultsFor none("none");
  CHECK_NOTHROW(opencl::set_faults("alloc:3,build:1,launch:10+"));
  CHECK(opencl::fault_events(opencl::FaultSite::launch) == 0);
}

TEST_CASE("a blur whose device allocation fails retries once with half-size tiles, same result") {
  const map::Map in = noise(77, 53, 5);
  opencl::Runtime fresh(cpu());  // its own buffer pool: the first buffer is a new allocation
  const map::Map expected = ops::blur(fresh, in, 2.0f, true, {}, ops::Schedule{64, 16, 4});
  opencl::Runtime runtime(cpu());
  FaultsFor fault("alloc:1");
  const map::Map retried = ops::blur(runtime, in, 2.0f, true, {}, ops::Schedule{64, 16, 4});
  CHECK(opencl::fault_events(opencl::FaultSite::allocation) >= 2);
  CHECK(test::max_abs_diff(retried, expected) < 1e-6);
  // Failing again at half size is a device error naming both tile sizes.
  opencl::Runtime twice(cpu());
  opencl::set_faults("alloc:1+");  // every allocation: the first try's and the retry's
  try {
    ops::blur(twice, in, 2.0f, true, {}, ops::Schedule{64, 16, 4});
    FAIL("expected a DeviceError");
  } catch (const DeviceError& e) {
    CHECK(std::string(e.what()).find("ops::blur(): device memory ran out with tiles of 64 and of "
                                     "32 texels") != std::string::npos);
  }
}

TEST_CASE(
    "a kernel launch that fails once is retried with half-size tiles, one that stays broken "
    "is a device error") {
  const map::Map n_s = noise(40, 40, 1), n_prev = noise(40, 40, 2);
  opencl::Runtime fresh(cpu());
  const map::Map expected = ops::build_detail(fresh, n_s, n_prev, 0.5f);
  opencl::Runtime runtime(cpu());
  FaultsFor fault("launch:1");
  CHECK(test::max_abs_diff(ops::build_detail(runtime, n_s, n_prev, 0.5f), expected) < 1e-6);
  opencl::set_faults("launch:1+");
  try {
    ops::build_detail(runtime, n_s, n_prev, 0.5f);
    FAIL("expected a DeviceError");
  } catch (const DeviceError& e) {
    CHECK(std::string(e.what()).find("clEnqueueNDRangeKernel failed with CL_OUT_OF_RESOURCES (-5): "
                                     "injected by FURROW_FAULTS") != std::string::npos);
  }
  CHECK(opencl::fault_events(opencl::FaultSite::launch) == 2);
}

TEST_CASE("a program build that fails: a cached binary is compiled again, a source is an error") {
  test::ScratchDir dir;
  {
    opencl::Runtime cold(cpu(), dir.path().string());
    FaultsFor fault("build:1");
    CHECK_THROWS_AS(cold.programs().get("smoke.cl", "-DOFFSET=3.0f"), DeviceError);
    opencl::set_faults("");
    cold.programs().get("smoke.cl", "-DOFFSET=3.0f");  // now compiled and on disk
    CHECK(cold.programs().stats().compiled == 1);
  }
  opencl::Runtime warm(cpu(), dir.path().string());
  FaultsFor fault("build:1");
  warm.programs().get("smoke.cl", "-DOFFSET=3.0f");
  CHECK(warm.programs().stats().disk_hits == 0);
  CHECK(warm.programs().stats().compiled == 1);
  CHECK(opencl::fault_events(opencl::FaultSite::build) == 2);
}
