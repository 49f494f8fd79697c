# libFuzzer targets, one per reader (README "Fuzzing"), and the program that writes their binary
# seeds. Built with FURROW_FUZZ=ON (clang; the whole build is instrumented for coverage) beside
# FURROW_SANITIZE=address,undefined; tools/fuzz.sh runs them, and each has a short ctest run.
set(FURROW_FUZZ_TARGETS obj ply off glb exr image detail_file landmarks face_template correspondence
    job keyframes tuning_profile weight_curves name_map frame_range manifest)

foreach(t ${FURROW_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(fuzz_${t} PRIVATE furrow::furrow furrow_warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_include_directories(make_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(make_fuzz_seeds PRIVATE furrow::furrow furrow_warnings JPEG::JPEG)

# A few seconds of each under the sanitizers: a smoke run, not the long one (tools/fuzz.sh
# --runs 1000000, README "Fuzzing").
foreach(t ${FURROW_FUZZ_TARGETS})
  add_test(NAME fuzz.${t}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tools/fuzz.sh --build ${PROJECT_BINARY_DIR}
                   --seconds 10 ${t})
  set_tests_properties(fuzz.${t} PROPERTIES ENVIRONMENT "${FURROW_TEST_ENV}" TIMEOUT 300)
endforeach()
