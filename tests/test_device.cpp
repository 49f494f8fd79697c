#include <doctest/doctest.h>

#include <string>

#include "furrow/error.hpp"
#include "furrow/opencl/device.hpp"
#include "furrow/opencl/runtime.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

TEST_CASE("PoCL's CPU device is listed with its properties") {
  const auto devices = opencl::list_devices();
  REQUIRE_MESSAGE(!devices.empty(), "no OpenCL device: is pocl-opencl-icd installed?");
  bool found_cpu = false;
  for (const auto& d : devices) {
    CHECK(!d.name.empty());
    CHECK(d.compute_units > 0);
    CHECK(d.global_memory > 0);
    CHECK(d.max_allocation > 0);
    CHECK(d.opencl_c_version.find("OpenCL C") != std::string::npos);
    found_cpu = found_cpu || d.type == "CPU";
  }
  CHECK(found_cpu);
}

TEST_CASE("device selectors: the default and an index and a type and a name substring") {
  const auto devices = opencl::list_devices();
  REQUIRE(!devices.empty());
  const int def = opencl::select_device(devices, "");
  bool any_gpu = false;
  for (const auto& d : devices) any_gpu = any_gpu || d.type == "GPU";
  CHECK(devices[std::size_t(def)].type == (any_gpu ? "GPU" : "CPU"));
  CHECK(opencl::select_device(devices, "0") == 0);
  CHECK(devices[std::size_t(opencl::select_device(devices, "cpu"))].type == "CPU");
  CHECK(devices[std::size_t(opencl::select_device(devices, "CPU"))].type == "CPU");
  const std::string platform = devices[0].platform_name;
  CHECK(opencl::select_device(devices, platform.substr(0, 5)) == 0);
  CHECK_THROWS_AS(opencl::select_device(devices, "99"), UsageError);
  CHECK_THROWS_AS(opencl::select_device(devices, "no-such-device-name"), UsageError);
  CHECK_THROWS_AS(opencl::select_device({}, ""), DeviceError);
}

TEST_CASE("the --device option wins over FURROW_DEVICE") {
  setenv("FURROW_DEVICE", "cpu", 1);
  CHECK(opencl::device_selector("") == "cpu");
  CHECK(opencl::device_selector("1") == "1");
  unsetenv("FURROW_DEVICE");
  CHECK(opencl::device_selector("") == "");
}

TEST_CASE("an OpenCL kernel really runs on the device") {
  opencl::Runtime runtime(opencl::RuntimeOptions{"cpu", "off"});
  const std::size_t n = 1000;
  std::vector<float> a(n), b(n), out(n, -1.0f);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = float(i);
    b[i] = 0.5f * float(i);
  }
  cl::Buffer da(runtime.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 4, a.data());
  cl::Buffer db(runtime.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 4, b.data());
  cl::Buffer dout(runtime.context(), CL_MEM_WRITE_ONLY, n * 4);
  auto kernel = runtime.kernel("smoke.cl", "scale_add", "-DOFFSET=0.25f");
  kernel.setArg(0, da);
  kernel.setArg(1, db);
  kernel.setArg(2, dout);
  kernel.setArg(3, 2.0f);
  runtime.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n));
  runtime.queue().enqueueReadBuffer(dout, CL_TRUE, 0, n * 4, out.data());
  for (std::size_t i = 0; i < n; ++i) REQUIRE(out[i] == 2.5f * float(i) + 0.25f);
}
