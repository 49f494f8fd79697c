// Helpers shared by the tests: where ../shared/data is, and scratch folders.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/opencl/runtime.hpp"

namespace furrow::test {

// ../shared/data beside the project root (or $FURROW_SHARED_DATA); empty when absent, so that
// tests using it skip with a message instead of failing in a clone elsewhere.
std::filesystem::path shared_data_dir();

// The shared data's folder or file `sub` ("ict-facekit", "exr", ...; "" for the data folder
// itself); an empty path, after a MESSAGE that the calling test case is skipped, when it is
// absent. Use as
//   const auto dir = test::shared_data_or_skip("exr");
//   if (dir.empty()) return;
std::filesystem::path shared_data_or_skip(const std::string& sub = "");

// One runtime on PoCL's CPU device shared by a test file's cases (kernels build once).
opencl::Runtime& cpu_runtime();

// The CPU devices when there are two or more; else empty, after FAILing when ctest asked for two
// (FURROW_EXPECT_TWO_DEVICES, set with POCL_DEVICES="pthread pthread") or a skip MESSAGE.
std::vector<opencl::DeviceInfo> two_cpu_devices();

// Largest |a - b| over every value of two maps; infinity on a shape mismatch or a NaN.
double max_abs_diff(const map::Map& a, const map::Map& b);

// The largest angle in degrees between the rotations of two quaternion maps (4 channels, the
// first normalized per texel), from the rotation between them: exact near zero, where the
// angle from a dot product is not.
double max_rotation_deg(const map::Map& a, const map::Map& b);

// A fresh, empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return m_path; }
  std::string file(const std::string& name) const { return (m_path / name).string(); }

 private:
  std::filesystem::path m_path;
};

}  // namespace furrow::test
