#include "furrow/opencl/fault_injection.hpp"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/opencl/cl_error.hpp"

namespace furrow::opencl {
namespace {

struct Plan {
  std::atomic<std::uint64_t> fail_at[3] = {0, 0, 0};     // 1-based; 0: never
  std::atomic<bool> onwards[3] = {false, false, false};  // "N+": the N-th and every later one
  std::atomic<std::uint64_t> seen[3] = {0, 0, 0};
};

Plan& plan() {
  static Plan p;
  return p;
}

void apply(const std::string& spec) {
  std::uint64_t at[3] = {0, 0, 0};
  bool onwards[3] = {false, false, false};
  std::stringstream entries(spec);
  for (std::string entry; std::getline(entries, entry, ',');) {
    if (entry.empty() || entry == "none") continue;
    const auto colon = entry.find(':');
    const std::string site = entry.substr(0, colon);
    const int index = site == "alloc" ? 0 : site == "build" ? 1 : site == "launch" ? 2 : -1;
    std::string count = colon == std::string::npos ? "" : entry.substr(colon + 1);
    const bool plus = !count.empty() && count.back() == '+';
    if (plus) count.pop_back();
    std::uint64_t n = 0;
    std::size_t used = 0;
    try {
      if (!count.empty() && count[0] != '-') n = std::stoull(count, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (index < 0 || used == 0 || used != count.size() || n == 0)
      throw UsageError("FURROW_FAULTS entry '" + entry +
                       "': expected alloc:N, build:N or launch:N with N >= 1 (the N-th event "
                       "fails; N+: it and every later one)");
    at[index] = n;
    onwards[index] = plus;
  }
  for (int i = 0; i < 3; ++i) {
    plan().fail_at[i] = at[i];
    plan().onwards[i] = onwards[i];
    plan().seen[i] = 0;
  }
}

void from_environment() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (const char* spec = std::getenv("FURROW_FAULTS")) apply(spec);
  });
}

}  // namespace

void set_faults(const std::string& spec) {
  from_environment();
  apply(spec);
}

void fault_point(FaultSite site, const char* where, const char* call) {
  from_environment();
  const int i = int(site);
  const std::uint64_t at = plan().fail_at[i];
  const std::uint64_t n = ++plan().seen[i];
  if (at == 0 || n < at || (n > at && !plan().onwards[i])) return;
  static constexpr cl_int k_codes[3] = {CL_MEM_OBJECT_ALLOCATION_FAILURE, CL_BUILD_PROGRAM_FAILURE,
                                        CL_OUT_OF_RESOURCES};
  throw ClError(where, call, k_codes[i], "injected by FURROW_FAULTS");
}

std::uint64_t fault_events(FaultSite site) {
  return plan().seen[int(site)];
}

}  // namespace furrow::opencl
