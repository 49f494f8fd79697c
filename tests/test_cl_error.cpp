#include <doctest/doctest.h>

#include <string>

#include "furrow/opencl/cl_error.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

TEST_CASE("cl error codes are named symbolically") {
  CHECK(opencl::error_name(CL_OUT_OF_RESOURCES) == "CL_OUT_OF_RESOURCES");
  CHECK(opencl::error_name(CL_INVALID_KERNEL_NAME) == "CL_INVALID_KERNEL_NAME");
  CHECK(opencl::error_name(-9999) == "CL_UNKNOWN_ERROR(-9999)");
}

TEST_CASE("a failed OpenCL call throws a device error naming the call and the error") {
  try {
    opencl::check(CL_MEM_OBJECT_ALLOCATION_FAILURE, "ops::blur()", "clCreateBuffer");
    FAIL("check() did not throw");
  } catch (const opencl::ClError& e) {
    const std::string what = e.what();
    CHECK(what.find("ops::blur()") != std::string::npos);
    CHECK(what.find("clCreateBuffer") != std::string::npos);
    CHECK(what.find("CL_MEM_OBJECT_ALLOCATION_FAILURE") != std::string::npos);
    CHECK(e.code() == CL_MEM_OBJECT_ALLOCATION_FAILURE);
    CHECK(e.Error::code() == ExitCode::device);
  }
}
