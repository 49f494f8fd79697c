# Throughput of the ops on the chosen device; prints a table and, with --json FILE, JSON lines.
add_executable(furrow_bench_ops bench_ops.cpp)
target_link_libraries(furrow_bench_ops PRIVATE furrow::furrow furrow_warnings)
