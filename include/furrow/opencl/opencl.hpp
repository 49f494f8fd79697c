// The one place that includes OpenCL-CLHPP, with the versions every target agrees on.
// Debian's CL/opencl.hpp does not compile with target 300 and minimum 120
// (docs/performance.md 3.7), so furrow targets OpenCL 1.2 throughout: it runs on PoCL and on
// every vendor driver.
#pragma once

#ifndef CL_HPP_TARGET_OPENCL_VERSION
#define CL_HPP_TARGET_OPENCL_VERSION 120
#endif
#ifndef CL_HPP_MINIMUM_OPENCL_VERSION
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#endif
#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#ifndef CL_HPP_ENABLE_EXCEPTIONS
#define CL_HPP_ENABLE_EXCEPTIONS
#endif
#include <CL/opencl.hpp>
