// OpenCL errors as exceptions that name the call and the error's symbolic name
// (CL_OUT_OF_RESOURCES, ...), so that a user sees "clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES
// (-5)" and not a bare number.
#pragma once

#include <string>

#include "furrow/error.hpp"
#include "furrow/opencl/opencl.hpp"

namespace furrow::opencl {

// "CL_OUT_OF_RESOURCES" for -5; "CL_UNKNOWN_ERROR(<code>)" for codes OpenCL does not define.
std::string error_name(cl_int code);

class ClError : public DeviceError {
 public:
  // `where`: furrow's function; `call`: the OpenCL call that failed.
  ClError(const std::string& where, const std::string& call, cl_int code,
          const std::string& detail = "");
  // `inner` as seen from `where` (a task of a graph): "where: <inner's message>", its code kept.
  ClError(const std::string& where, const ClError& inner);
  cl_int code() const noexcept { return m_code; }
  const std::string& call() const noexcept { return m_call; }

 private:
  cl_int m_code;
  std::string m_call;
};

// A program that failed to build: the message carries the build log.
class BuildError : public DeviceError {
 public:
  BuildError(const std::string& program, const std::string& options, const std::string& log);
  const std::string& log() const noexcept { return m_log; }

 private:
  std::string m_log;
};

// Throws ClError when code != CL_SUCCESS.
void check(cl_int code, const char* where, const char* call);

// Turns OpenCL-CLHPP's cl::Error into ClError; use in catch blocks at API boundaries.
[[noreturn]] void rethrow(const cl::Error& error, const char* where);

}  // namespace furrow::opencl
