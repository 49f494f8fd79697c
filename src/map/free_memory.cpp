#include "furrow/map/free_memory.hpp"

#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "furrow/map/map.hpp"

// jemalloc's control interface, bound only where the program links jemalloc (the furrow
// command and the benchmarks); null in the tests and under the sanitizers.
extern "C" int mallctl(const char* name, void* oldp, std::size_t* oldlenp, void* newp,
                       std::size_t newlen) __attribute__((weak));

namespace furrow::map {
namespace {

std::atomic<int> g_before_maps{0};  // FreeMemoryBeforeMaps alive

// A size_t statistic of jemalloc's, as of its last epoch; 0 where it cannot be read.
std::size_t statistic(const char* name) {
  std::size_t value = 0, length = sizeof value;
  return mallctl(name, &value, &length, nullptr, 0) == 0 ? value : 0;
}

}  // namespace

void return_free_memory() {
  // "arena.<MALLCTL_ARENAS_ALL>.purge", MALLCTL_ARENAS_ALL being 4096 (jemalloc.h): every arena.
  if (mallctl) mallctl("arena.4096.purge", nullptr, nullptr, nullptr, 0);
}

bool return_free_memory_if_much() {
  if (!mallctl) return false;
  std::uint64_t epoch = 1;  // refreshes the statistics
  std::size_t length = sizeof epoch;
  if (mallctl("epoch", &epoch, &length, &epoch, sizeof epoch) != 0) return false;
  const std::size_t resident = statistic("stats.resident"),
                    allocated = statistic("stats.allocated");
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (resident <= allocated || pages <= 0 || page <= 0) return false;
  if (double(resident - allocated) <= double(pages) * double(page) / 8) return false;
  return_free_memory();
  return true;
}

FreeMemoryBeforeMaps::FreeMemoryBeforeMaps() {
  ++g_before_maps;
}
FreeMemoryBeforeMaps::~FreeMemoryBeforeMaps() {
  --g_before_maps;
}

void detail::make_room_for(std::size_t bytes) {
  if (g_before_maps.load() > 0 && bytes >= (std::size_t(32) << 20)) return_free_memory_if_much();
}

}  // namespace furrow::map
