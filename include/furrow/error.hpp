// furrow's error types and the exit codes the command line maps them to.
//
// A user mistake (a bad file, a bad option, a value out of range) and a bug (a broken
// invariant) are different errors: the first is the user's to fix and says exactly what was
// expected; the second is ours and asks for a report. Every message names where it was raised
// (`Class::method()` or the function), the file or value at fault, and what was expected.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace furrow {

// Documented in README.md ("Exit codes"); the command line returns these.
enum class ExitCode : int {
  ok = 0,
  internal = 1,    // a bug in furrow: an invariant did not hold
  usage = 2,       // a bad command line: unknown option, missing argument, value out of range
  input = 3,       // a bad input file or value: missing, truncated, corrupt, wrong channels or size
  device = 4,      // the OpenCL device failed: no device, build failure, out of resources
  output = 5,      // an output could not be written
  cancelled = 6,   // the run was cancelled
  incomplete = 7,  // `furrow batch --status`: frames of the batch are not complete yet
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& what) : std::runtime_error(what), m_code(code) {}
  ExitCode code() const noexcept { return m_code; }

 private:
  ExitCode m_code;
};

// A bad input file or value.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(ExitCode::input, what) {}
};

// A bad command line or option value.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& what) : Error(ExitCode::usage, what) {}
};

// An output that could not be written (permissions, disk full, ...).
class OutputError : public Error {
 public:
  explicit OutputError(const std::string& what) : Error(ExitCode::output, what) {}
};

// A device that could not be found or used; opencl::ClError derives from it.
class DeviceError : public Error {
 public:
  explicit DeviceError(const std::string& what) : Error(ExitCode::device, what) {}
};

// A number as a message shows it: six significant digits (0.25, 1e+300), never the 300 digits
// of std::to_string(1e300) or its 0.000000 for 1e-300.
inline std::string number_text(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

// A broken invariant: a bug in furrow.
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& what) : Error(ExitCode::internal, what) {}
};

}  // namespace furrow
