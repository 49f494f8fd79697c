#include "furrow/opencl/cl_error.hpp"

namespace furrow::opencl {

std::string error_name(cl_int code) {
  switch (code) {
#define FURROW_CL_ERROR(name) \
  case name:                  \
    return #name;
    FURROW_CL_ERROR(CL_SUCCESS)
    FURROW_CL_ERROR(CL_DEVICE_NOT_FOUND)
    FURROW_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
    FURROW_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
    FURROW_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    FURROW_CL_ERROR(CL_OUT_OF_RESOURCES)
    FURROW_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
    FURROW_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
    FURROW_CL_ERROR(CL_MEM_COPY_OVERLAP)
    FURROW_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
    FURROW_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    FURROW_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
    FURROW_CL_ERROR(CL_MAP_FAILURE)
    FURROW_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    FURROW_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    FURROW_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
    FURROW_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
    FURROW_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
    FURROW_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
    FURROW_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    FURROW_CL_ERROR(CL_INVALID_VALUE)
    FURROW_CL_ERROR(CL_INVALID_DEVICE_TYPE)
    FURROW_CL_ERROR(CL_INVALID_PLATFORM)
    FURROW_CL_ERROR(CL_INVALID_DEVICE)
    FURROW_CL_ERROR(CL_INVALID_CONTEXT)
    FURROW_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
    FURROW_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
    FURROW_CL_ERROR(CL_INVALID_HOST_PTR)
    FURROW_CL_ERROR(CL_INVALID_MEM_OBJECT)
    FURROW_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    FURROW_CL_ERROR(CL_INVALID_IMAGE_SIZE)
    FURROW_CL_ERROR(CL_INVALID_SAMPLER)
    FURROW_CL_ERROR(CL_INVALID_BINARY)
    FURROW_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
    FURROW_CL_ERROR(CL_INVALID_PROGRAM)
    FURROW_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
    FURROW_CL_ERROR(CL_INVALID_KERNEL_NAME)
    FURROW_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
    FURROW_CL_ERROR(CL_INVALID_KERNEL)
    FURROW_CL_ERROR(CL_INVALID_ARG_INDEX)
    FURROW_CL_ERROR(CL_INVALID_ARG_VALUE)
    FURROW_CL_ERROR(CL_INVALID_ARG_SIZE)
    FURROW_CL_ERROR(CL_INVALID_KERNEL_ARGS)
    FURROW_CL_ERROR(CL_INVALID_WORK_DIMENSION)
    FURROW_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
    FURROW_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
    FURROW_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
    FURROW_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
    FURROW_CL_ERROR(CL_INVALID_EVENT)
    FURROW_CL_ERROR(CL_INVALID_OPERATION)
    FURROW_CL_ERROR(CL_INVALID_GL_OBJECT)
    FURROW_CL_ERROR(CL_INVALID_BUFFER_SIZE)
    FURROW_CL_ERROR(CL_INVALID_MIP_LEVEL)
    FURROW_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
    FURROW_CL_ERROR(CL_INVALID_PROPERTY)
    FURROW_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR)
    FURROW_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
    FURROW_CL_ERROR(CL_INVALID_LINKER_OPTIONS)
    FURROW_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef FURROW_CL_ERROR
    case -1001:  // CL_PLATFORM_NOT_FOUND_KHR, from the ICD loader when no driver is installed
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "CL_UNKNOWN_ERROR(" + std::to_string(code) + ")";
  }
}

ClError::ClError(const std::string& where, const std::string& call, cl_int code,
                 const std::string& detail)
    : DeviceError(where + ": " + call + " failed with " + error_name(code) + " (" +
                  std::to_string(code) + ")" + (detail.empty() ? "" : ": " + detail)),
      m_code(code),
      m_call(call) {}

ClError::ClError(const std::string& where, const ClError& inner)
    : DeviceError(where + ": " + inner.what()), m_code(inner.code()), m_call(inner.call()) {}

BuildError::BuildError(const std::string& program, const std::string& options,
                       const std::string& log)
    : DeviceError("opencl::ProgramCache::get(): building kernels/" + program + " with options \"" +
                  options + "\" failed; build log:\n" + log),
      m_log(log) {}

void check(cl_int code, const char* where, const char* call) {
  if (code != CL_SUCCESS) throw ClError(where, call, code);
}

void rethrow(const cl::Error& error, const char* where) {
  throw ClError(where, error.what(), error.err());
}

}  // namespace furrow::opencl
