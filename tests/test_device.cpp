#include <doctest/doctest.h>

#include <string>
#include <vector>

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

TEST_CASE(
    "several devices of one kind: a list, or all of the default's type, mixed kinds refused") {
  auto device = [](int index, std::string type, std::string name) {
    opencl::DeviceInfo d;
    d.index = index;
    d.type = std::move(type);
    d.name = std::move(name);
    d.platform_name = d.type == "GPU" ? "NVIDIA CUDA" : "Portable Computing Language";
    d.driver_version = "1";
    return d;
  };
  const std::vector<opencl::DeviceInfo> two_gpus_a_cpu{
      device(0, "CPU", "cpu-haswell"), device(1, "GPU", "H100"), device(2, "GPU", "H100")};
  CHECK(opencl::select_devices(two_gpus_a_cpu, "all") == std::vector<int>{1, 2});
  CHECK(opencl::select_devices(two_gpus_a_cpu, "2,1") == std::vector<int>{2, 1});
  CHECK(opencl::select_devices(two_gpus_a_cpu, "cpu") == std::vector<int>{0});
  CHECK(opencl::select_devices(two_gpus_a_cpu, "") == std::vector<int>{1});
  const std::vector<opencl::DeviceInfo> two_cpus{device(0, "CPU", "cpu-haswell"),
                                                 device(1, "CPU", "cpu-haswell")};
  CHECK(opencl::select_devices(two_cpus, "all") == std::vector<int>{0, 1});
  auto refused = [](const std::vector<opencl::DeviceInfo>& ds, const std::string& sel) {
    try {
      opencl::select_devices(ds, sel);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(refused(two_gpus_a_cpu, "0,1").find("expected devices of one kind") != std::string::npos);
  CHECK(refused(two_gpus_a_cpu, "1,1").find("chooses device 1 twice") != std::string::npos);
  CHECK(refused(two_gpus_a_cpu, "1,").find("empty selector") != std::string::npos);
  CHECK(refused(two_gpus_a_cpu, "1,9").find("out of range") != std::string::npos);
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
