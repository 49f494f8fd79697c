#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "furrow/opencl/cl_error.hpp"
#include "furrow/opencl/kernel_source.hpp"
#include "furrow/opencl/runtime.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

TEST_CASE("programs are cached in memory per options and on disk across contexts") {
  test::ScratchDir dir;
  const auto devices = opencl::list_devices();
  const auto& cpu = devices[std::size_t(opencl::select_device(devices, "cpu"))];
  {
    opencl::Runtime runtime(cpu, dir.path().string());
    runtime.programs().get("smoke.cl", "-DOFFSET=1.0f");
    runtime.programs().get("smoke.cl", "-DOFFSET=1.0f");
    runtime.programs().get("smoke.cl", "-DOFFSET=2.0f");
    const auto s = runtime.programs().stats();
    CHECK(s.compiled == 2);
    CHECK(s.memory_hits == 1);
    CHECK(s.disk_hits == 0);
  }
  {
    // A new context knows nothing in memory: both builds must come from disk.
    opencl::Runtime runtime(cpu, dir.path().string());
    runtime.programs().get("smoke.cl", "-DOFFSET=1.0f");
    runtime.programs().get("smoke.cl", "-DOFFSET=2.0f");
    const auto s = runtime.programs().stats();
    CHECK(s.compiled == 0);
    CHECK(s.disk_hits == 2);
  }
}

TEST_CASE("a corrupt cache file is ignored and rewritten") {
  test::ScratchDir dir;
  const auto devices = opencl::list_devices();
  const auto& cpu = devices[std::size_t(opencl::select_device(devices, "cpu"))];
  { opencl::Runtime(cpu, dir.path().string()).programs().get("smoke.cl"); }
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    std::ofstream(entry.path(), std::ios::binary | std::ios::trunc) << "garbage";
  }
  opencl::Runtime runtime(cpu, dir.path().string());
  runtime.programs().get("smoke.cl");
  CHECK(runtime.programs().stats().compiled == 1);
  opencl::Runtime again(cpu, dir.path().string());
  again.programs().get("smoke.cl");
  CHECK(again.programs().stats().disk_hits == 1);
}

TEST_CASE("a failed build throws with the build log") {
  const auto devices = opencl::list_devices();
  opencl::Runtime runtime(devices[std::size_t(opencl::select_device(devices, "cpu"))], "off");
  try {
    runtime.programs().get("smoke.cl", "-DOFFSET=this_is_not_defined");
    FAIL("the build did not fail");
  } catch (const opencl::BuildError& e) {
    CHECK(std::string(e.what()).find("smoke.cl") != std::string::npos);
    CHECK(std::string(e.what()).find("this_is_not_defined") != std::string::npos);
    CHECK(!e.log().empty());
  }
}

TEST_CASE("FURROW_KERNEL_DIR loads kernels from a folder instead of the embedded copies") {
  test::ScratchDir dir;
  std::ofstream(dir.file("smoke.cl")) << "// edited\n__kernel void edited(){}\n";
  setenv("FURROW_KERNEL_DIR", dir.path().c_str(), 1);
  const std::string edited = opencl::kernel_source("smoke.cl");
  setenv("FURROW_KERNEL_DIR", (dir.path() / "missing").c_str(), 1);
  CHECK_THROWS_AS(opencl::kernel_source("smoke.cl"), InputError);
  unsetenv("FURROW_KERNEL_DIR");
  CHECK(edited.find("edited") != std::string::npos);
  CHECK(opencl::kernel_source("smoke.cl").find("scale_add") != std::string::npos);
  CHECK_THROWS_AS(opencl::kernel_source("no_such_kernel.cl"), InternalError);
}
