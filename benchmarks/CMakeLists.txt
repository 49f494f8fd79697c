# Every benchmark runs on the command's allocator (tools/CMakeLists.txt: furrow_allocator), so
# that its figures are those of `furrow`: glibc's costs a 1024 frame 25 % more in page faults.
# Throughput of the ops on the chosen device against OpenCV and the bandwidth limit; prints a
# table and, with --json FILE, JSON lines. OpenCV is used by the benchmarks only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_executable(furrow_bench_ops bench_ops.cpp)
target_link_libraries(furrow_bench_ops PRIVATE furrow::furrow furrow_allocator furrow_warnings ${OpenCV_LIBS})
target_include_directories(furrow_bench_ops SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The pipeline's host-and-device steps on generated faces: correspondence, bake, frames.
add_executable(furrow_bench_pipeline bench_pipeline.cpp)
target_link_libraries(furrow_bench_pipeline PRIVATE furrow::furrow furrow_allocator furrow_warnings)

# What each OpenEXR codec costs on a given file: size, encode and decode time, exactness.
add_executable(furrow_bench_codecs bench_codecs.cpp)
target_link_libraries(furrow_bench_codecs PRIVATE furrow::furrow furrow_allocator furrow_warnings)

# A whole take as `furrow run` converts it, read back from its trace: per-stage times per frame.
add_executable(furrow_bench_take bench_take.cpp)
target_link_libraries(furrow_bench_take PRIVATE furrow::furrow furrow_allocator furrow_warnings)

# Whether a detail scale could be held at a lower resolution: the error of averaging it over
# blocks and reconstructing it bilinearly, per scale, against a bound in degrees.
add_executable(furrow_bench_coarse_scale bench_coarse_scale.cpp)
target_link_libraries(furrow_bench_coarse_scale PRIVATE furrow::furrow furrow_allocator furrow_warnings)
