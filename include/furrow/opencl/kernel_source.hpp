// The OpenCL C sources of kernels/, embedded into the binary at build time
// (cmake/embed_kernels.cmake). While editing kernels, set FURROW_KERNEL_DIR to a folder (such as
// the repo's kernels/) and they are read from there instead, without rebuilding.
//
// A line `#include "name.cl"` is replaced by that kernel file's text (once per program), so that
// kernels share helpers without a file system at run time.
#pragma once

#include <string>
#include <vector>

namespace furrow::opencl {

// The source of kernels/<name> with its includes expanded; throws InternalError for an unknown
// name, InputError when FURROW_KERNEL_DIR is set and the file cannot be read.
std::string kernel_source(const std::string& name);

// Names of the embedded kernel files, e.g. "blur.cl".
std::vector<std::string> embedded_kernel_names();

}  // namespace furrow::opencl
