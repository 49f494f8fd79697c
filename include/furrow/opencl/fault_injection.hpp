// Device failures on purpose, to test what furrow does when a driver fails (README "Faults"):
// FURROW_FAULTS="alloc:3,build:1,launch:10" makes the 3rd device buffer allocation, the 1st
// program build and the 10th kernel launch of the process fail as a driver would
// (CL_MEM_OBJECT_ALLOCATION_FAILURE, CL_BUILD_PROGRAM_FAILURE, CL_OUT_OF_RESOURCES); "launch:5+"
// fails the 5th and every later one (a device that stays broken). What follows is furrow's real
// handling: an op called on its own whose device memory or resources ran out retries once with
// half-size tiles, a cached program binary the driver refuses is compiled again from source,
// and every other failure is a device error (exit 4) that leaves no partial output.
#pragma once

#include <cstdint>
#include <string>

namespace furrow::opencl {

enum class FaultSite { allocation, build, launch };

// The plan in force: FURROW_FAULTS at the first fault point, until set_faults() replaces it.
// "" or "none": no fault. Throws UsageError naming the entry on a spec it cannot read.
void set_faults(const std::string& spec);

// Counts one event at `site`; when it is the one the plan picks, throws ClError naming `where`
// and `call` with the code a driver would give.
void fault_point(FaultSite site, const char* where, const char* call);

// Events counted at `site` since the plan was set (for tests).
std::uint64_t fault_events(FaultSite site);

}  // namespace furrow::opencl
