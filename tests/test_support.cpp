#include "test_support.hpp"

#include <doctest/doctest.h>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "furrow/ops/quaternion.hpp"

namespace furrow::test {

double max_rotation_deg(const map::Map& a, const map::Map& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    const ops::Quat p{a.get(4 * i), a.get(4 * i + 1), a.get(4 * i + 2), a.get(4 * i + 3)};
    const ops::Quat q{b.get(4 * i), b.get(4 * i + 1), b.get(4 * i + 2), b.get(4 * i + 3)};
    worst = std::max(worst, double(ops::angle(ops::mul(ops::normalize(p), ops::conj(q)))) * 180.0 /
                                3.14159265358979);
  }
  return worst;
}

std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("FURROW_SHARED_DATA")) {
    if (std::filesystem::is_directory(env)) return env;
  }
  const std::filesystem::path p =
      std::filesystem::path(FURROW_SOURCE_DIR) / ".." / "shared" / "data";
  if (std::filesystem::is_directory(p)) return std::filesystem::canonical(p);
  return {};
}

std::filesystem::path shared_data_or_skip(const std::string& sub) {
  const std::filesystem::path root = shared_data_dir();
  const std::filesystem::path p = sub.empty() || root.empty() ? root : root / sub;
  std::error_code ec;
  if (!p.empty() && std::filesystem::exists(p, ec)) return p;
  const std::string skipped =
      "skipped: ../shared/data" + (sub.empty() ? std::string() : "/" + sub) + " is absent";
  MESSAGE(skipped);
  return {};
}

opencl::Runtime& cpu_runtime() {
  static opencl::Runtime rt(opencl::RuntimeOptions{"cpu", ""});
  return rt;
}

std::vector<opencl::DeviceInfo> two_cpu_devices() {
  std::vector<opencl::DeviceInfo> cpus;
  for (const auto& d : opencl::list_devices())
    if (d.type == "CPU") cpus.push_back(d);
  if (cpus.size() >= 2) return cpus;
  if (std::getenv("FURROW_EXPECT_TWO_DEVICES")) FAIL("POCL_DEVICES did not give two devices");
  MESSAGE("skipped here: one CPU device (ctest runs this with POCL_DEVICES=\"pthread pthread\")");
  return {};
}

double max_abs_diff(const map::Map& a, const map::Map& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels())
    return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t i = 0; i < a.value_count(); ++i) {
    const double d = std::fabs(double(a.get(i)) - double(b.get(i)));
    if (std::isnan(d)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, d);
  }
  return worst;
}

ScratchDir::ScratchDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  m_path = std::filesystem::temp_directory_path() /
           ("furrow-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + "-" +
            std::to_string(rd()));
  std::filesystem::create_directories(m_path);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(m_path, ec);
}

}  // namespace furrow::test
