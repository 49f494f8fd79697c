find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_executable(furrow_tests
  main.cpp
  test_support.cpp
  test_name_table.cpp
  test_map.cpp
  test_tile_grid.cpp
  test_atomic_file.cpp
  test_exr_io.cpp
  test_image_io.cpp
  test_map_info.cpp
  test_content_check.cpp
  test_cl_error.cpp
  test_device.cpp
  test_program_cache.cpp
  test_blur.cpp
  test_blur_box5.cpp
  test_support_op.cpp
  test_quaternion_ops.cpp
  test_quaternion_log_ops.cpp
  test_extract.cpp
  test_task_graph.cpp
  test_executor.cpp
  test_trace_picture.cpp
  test_target.cpp
  test_extract_files.cpp
  test_tile_chain.cpp
  test_sparse_map.cpp
  test_exr_compression.cpp
  test_exr_row_reader.cpp
  test_exr_tile_writer.cpp
  test_mesh_io.cpp
  test_gltf_writer.cpp
  test_udim.cpp
  test_face_template.cpp
  test_template_coverage.cpp
  test_correspondence.cpp
  test_correspondence_check.cpp
  test_bake.cpp
  test_deformation_transfer.cpp
  test_smooth.cpp
  test_large_scale.cpp
  test_transfer.cpp
  test_frame_graph.cpp
  test_sequence.cpp
  test_tangent_space.cpp
  test_preview.cpp
  test_metrics_synth.cpp
  test_tuning_profile.cpp
  test_tune.cpp
  test_job.cpp
  test_batch.cpp
  test_input_limits.cpp
  test_fault_injection.cpp
)
target_link_libraries(furrow_tests PRIVATE furrow::furrow doctest::doctest furrow_warnings TinyGLTF::TinyGLTF
                      OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json)
target_compile_definitions(furrow_tests PRIVATE
  FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The graph tests whose tasks all run on host threads (doctest suite "host tasks"), alone: the
# ThreadSanitizer build (README "Sanitizers") builds and runs only this, since PoCL's own
# threads are not instrumented and device tasks would report false races.
add_executable(furrow_host_task_tests main.cpp test_support.cpp test_task_graph.cpp
               test_executor.cpp)
target_link_libraries(furrow_host_task_tests PRIVATE furrow_graph furrow_map furrow_ops
                      doctest::doctest furrow_warnings)
target_compile_definitions(furrow_host_task_tests PRIVATE FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Each doctest case becomes one ctest test.
# PoCL's and LLVM's own allocations live until exit; the sanitizer build suppresses only those.
# A tuning profile of the user's (~/.config/furrow) never changes what a test computes.
set(FURROW_TEST_ENV "FURROW_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "FURROW_PROFILES=off"
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/lsan.supp")
# A ctest test whose filter matches no case fails rather than passing empty (a ';' in a case's
# name splits it in CMake's lists, and the case never ran).
doctest_discover_tests(furrow_tests PROPERTIES ENVIRONMENT "${FURROW_TEST_ENV}"
                       FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")

# A second process must find the kernels in furrow's on-disk cache and compile nothing. PoCL's
# own cache points at a fresh folder too, so that it cannot hide a miss.
set(_cache ${CMAKE_CURRENT_BINARY_DIR}/program_cache_test)
add_test(NAME program_cache.cold_process
  COMMAND ${CMAKE_COMMAND} -E env FURROW_CACHE_DIR=${_cache}/furrow POCL_CACHE_DIR=${_cache}/pocl1
          $<TARGET_FILE:furrow_cli> kernels --device cpu)
add_test(NAME program_cache.clean
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_cache})
add_test(NAME program_cache.warm_process_compiles_nothing
  COMMAND ${CMAKE_COMMAND} -E env FURROW_CACHE_DIR=${_cache}/furrow POCL_CACHE_DIR=${_cache}/pocl2
          $<TARGET_FILE:furrow_cli> kernels --device cpu)
set_tests_properties(program_cache.clean PROPERTIES FIXTURES_SETUP pcache_clean)
set_tests_properties(program_cache.cold_process PROPERTIES FIXTURES_REQUIRED pcache_clean
  FIXTURES_SETUP pcache_cold PASS_REGULAR_EXPRESSION "compiled: [1-9]")
set_tests_properties(program_cache.warm_process_compiles_nothing PROPERTIES
  FIXTURES_REQUIRED "pcache_clean;pcache_cold" PASS_REGULAR_EXPRESSION "compiled: 0, disk hits: [1-9]")

# `cmake --install` gives a package that another project finds and links.
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/install_test)
set(_consumer_flags "")
if(FURROW_SANITIZE)
  set(_consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=${FURROW_SANITIZE}")
endif()
add_test(NAME install.find_package_consumer_builds_and_runs
  COMMAND sh -c "rm -rf '${_prefix}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --prefix '${_prefix}/usr' >/dev/null && '${CMAKE_COMMAND}' -S '${CMAKE_CURRENT_SOURCE_DIR}/install_consumer' -B '${_prefix}/build' -DCMAKE_PREFIX_PATH='${_prefix}/usr' -DCMAKE_BUILD_TYPE=Release ${_consumer_flags} >/dev/null && '${CMAKE_COMMAND}' --build '${_prefix}/build' >/dev/null && '${_prefix}/build/consumer'")
set_tests_properties(install.find_package_consumer_builds_and_runs PROPERTIES
  PASS_REGULAR_EXPRESSION "furrow linked and ran" TIMEOUT 300)

# Two PoCL devices in one process: placement over several devices.
add_test(NAME graph.two_pocl_devices
  COMMAND ${CMAKE_COMMAND} -E env "POCL_DEVICES=pthread pthread" FURROW_EXPECT_TWO_DEVICES=1
          $<TARGET_FILE:furrow_tests> "--test-case=two devices*")

# The same suite with zero copy off: square tiles with halos on every side, and copies.
add_test(NAME ops.square_tiles_without_zero_copy
  COMMAND ${CMAKE_COMMAND} -E env FURROW_ZERO_COPY=0 $<TARGET_FILE:furrow_tests>
          "--test-case-exclude=two devices*")

# Every process-level test gets the same environment as the doctest cases.
set_tests_properties(program_cache.cold_process program_cache.warm_process_compiles_nothing
  install.find_package_consumer_builds_and_runs graph.two_pocl_devices
  ops.square_tiles_without_zero_copy PROPERTIES ENVIRONMENT "${FURROW_TEST_ENV}")

# The default face template regenerates from ICT-FaceKit byte for byte.
add_test(NAME template.regenerates
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:furrow_make_face_template>
          -DICT=${PROJECT_SOURCE_DIR}/../shared/data/ict-facekit
          -DEXPECTED=${PROJECT_SOURCE_DIR}/templates/face68.json
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/face68.regenerated.json
          -P ${PROJECT_SOURCE_DIR}/cmake/regenerate_template.cmake)

# The mesh-side command line on the shared faces, end to end.
add_test(NAME cli.faces_to_atlas_maps
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_faces.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_faces)
set_tests_properties(cli.faces_to_atlas_maps PROPERTIES PASS_REGULAR_EXPRESSION "cli faces: ok|skipped")

# furrow run / animate end to end, sequences, captures and their error paths (tests/cli_sequences.sh).
add_test(NAME cli.sequences_and_jobs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sequences.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_sequences
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.sequences_and_jobs PROPERTIES PASS_REGULAR_EXPRESSION "cli sequences: ok|skipped")

# furrow demo end to end on generated faces (tests/cli_demo.sh): nothing downloaded.
add_test(NAME cli.demo
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_demo.sh $<TARGET_FILE:furrow_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/cli_demo)
# Its 224k-vertex faces take minutes in an unoptimized sanitizer build.
if(FURROW_SANITIZE)
  set(FURROW_DEMO_TIMEOUT 3000)
else()
  set(FURROW_DEMO_TIMEOUT 600)
endif()
set_tests_properties(cli.demo PROPERTIES PASS_REGULAR_EXPRESSION "cli demo: ok"
                     TIMEOUT ${FURROW_DEMO_TIMEOUT})

# The real-face evaluation on Jerry the Ogre (tests/cli_evaluate_jerry.sh).
add_test(NAME cli.evaluate_jerry
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_evaluate_jerry.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_evaluate_jerry
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.evaluate_jerry PROPERTIES PASS_REGULAR_EXPRESSION "cli evaluate-jerry: ok|skipped")

# furrow tune, profiles and their lookup from the command line (tests/cli_tune.sh).
add_test(NAME cli.tune_and_profiles
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tune.sh $<TARGET_FILE:furrow_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/cli_tune)
# Tuning compiles kernels for schedules no earlier test cached: PoCL's and LLVM's allocations are
# suppressed in the sanitizer build as for the unit tests (the script sets its own profiles file).
set_tests_properties(cli.tune_and_profiles PROPERTIES PASS_REGULAR_EXPRESSION "cli tune: ok"
                     ENVIRONMENT "${FURROW_TEST_ENV}")

# The command-line contract of docs/cli.md over every command (tests/cli_contract.sh).
add_test(NAME cli.contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract.sh $<TARGET_FILE:furrow_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/cli_contract)
set_tests_properties(cli.contract PROPERTIES PASS_REGULAR_EXPRESSION "cli contract: ok")
# Tiny files that declare huge sizes, sizes that would wrap and numbers that are not: refused
# with their exit codes and messages, under 300 MB each (tests/cli_hostile.sh).
add_test(NAME cli.hostile_inputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile.sh $<TARGET_FILE:furrow_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/cli_hostile)
set_tests_properties(cli.hostile_inputs PROPERTIES PASS_REGULAR_EXPRESSION "cli hostile: ok"
                     ENVIRONMENT "${FURROW_TEST_ENV}")
# Every docs/<file>.md reference in the code and the docs resolves to a heading, and nothing
# cites the project notes outside the repository (tests/check_doc_references.sh).
add_test(NAME docs.references
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_references.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.references PROPERTIES PASS_REGULAR_EXPRESSION "doc references: ok")

# The fuzz targets and their smoke runs (FURROW_FUZZ=ON, README "Fuzzing").
if(FURROW_FUZZ)
  add_subdirectory(fuzz)
endif()

# furrow's MikkTSpace tangents against the reference implementation (npm mikktspace under Node,
# installed into web/ by tools/install.sh): tests/mikktspace_golden.cpp. Exit 77 (no Node) is a
# skip, said as one.
add_executable(furrow_mikktspace_golden mikktspace_golden.cpp)
target_link_libraries(furrow_mikktspace_golden PRIVATE furrow::furrow furrow_warnings)
add_test(NAME mesh.mikktspace_reference
  COMMAND furrow_mikktspace_golden ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mikktspace_golden)
set_tests_properties(mesh.mikktspace_reference PROPERTIES SKIP_RETURN_CODE 77
                     PASS_REGULAR_EXPRESSION "mikktspace reference: ok")

# furrow export: the engine pack, its grouping and real-time-vs-exact measure, its glTF through the
# Khronos validator, its error paths (tests/cli_export.sh).
add_test(NAME cli.export
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_export.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_export
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.export PROPERTIES PASS_REGULAR_EXPRESSION "cli export: ok|skipped"
                     ENVIRONMENT "${FURROW_TEST_ENV}" TIMEOUT 600)

# furrow view in a real browser: Debian's chromium through playwright-core (tests/cli_view.sh,
# web/test/browser_test.mjs). Exit 77 (no chromium or Node) is a skip, said as one.
add_test(NAME cli.view
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_view.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_view
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.view PROPERTIES PASS_REGULAR_EXPRESSION "cli view: ok|skipped"
                     SKIP_RETURN_CODE 77 ENVIRONMENT "${FURROW_TEST_ENV}" TIMEOUT 600)

# furrow batch and run: shared setups, the setup cache, chunks, resuming after SIGKILL, SIGTERM,
# --status, bad manifests (tests/cli_batch.sh).
add_test(NAME cli.batch
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch.sh $<TARGET_FILE:furrow_cli>
          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/cli_batch
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.batch PROPERTIES PASS_REGULAR_EXPRESSION "cli batch: ok|skipped")

# furrow batch on a real single-node Slurm started by the test (tests/slurm_batch.sh,
# tools/slurm/): a setup job, a 4-task array with one failing chunk, its resubmission alone.
# Exit 77 (Slurm cannot start here, or ../shared/data is absent) is a skip, said as one.
add_test(NAME slurm.batch
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_batch.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:furrow_cli>)
set_tests_properties(slurm.batch PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "PASS: slurm batch")
