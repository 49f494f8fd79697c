// jemalloc's settings for the furrow command and the benchmarks (linked when tools/CMakeLists.txt
// finds jemalloc; not under the sanitizers, which bring their own allocator). furrow allocates and
// frees maps of hundreds of MB many times a run (each op's output, each band); glibc returns every
// such block to the kernel on free, so each new map faulted its pages in again, zeroed by the
// kernel: 10 s of system time in a 17.6 s `furrow extract` at 4096. Kept and reused instead (freed
// pages are never purged, so the process holds its peak, as it would at its peak anyway), on huge
// pages (512 times fewer faults), the same extraction takes 13.9 s with 2.9 s of system time
// (docs/performance.md 2.4). The environment's MALLOC_CONF still overrides these.
extern "C" {
// NOLINTNEXTLINE: the name jemalloc reads.
const char* malloc_conf = "thp:always,metadata_thp:auto,dirty_decay_ms:-1,muzzy_decay_ms:-1";
}
