add_executable(furrow_cli
  furrow/main.cpp
  furrow/command.cpp
  furrow/results.cpp
  furrow/progress.cpp
  furrow/cmd_devices.cpp
  furrow/cmd_info.cpp
  furrow/cmd_kernels.cpp
  furrow/cmd_tune.cpp
  furrow/cmd_extract.cpp
  furrow/cmd_normals.cpp
  furrow/cmd_correspond.cpp
  furrow/cmd_landmarks.cpp
  furrow/cmd_correspond_error.cpp
  furrow/cmd_bake.cpp
  furrow/cmd_resample.cpp
  furrow/cmd_transfer.cpp
  furrow/cmd_animate.cpp
  furrow/transfer_inputs.cpp
  furrow/sequence_source.cpp
  furrow/cmd_run.cpp
  furrow/cmd_export.cpp
  furrow/cmd_view.cpp
  furrow/cmd_batch.cpp
  furrow/cmd_cache.cpp
  furrow/cmd_preview.cpp
  furrow/cmd_smooth.cpp
  furrow/cmd_synth.cpp
  furrow/cmd_demo.cpp
  furrow/cmd_evaluate_jerry.cpp
  furrow/atlas_source.cpp
  furrow/schedule_options.cpp
  furrow/stop_signals.cpp
  furrow/trace_options.cpp
)
set_target_properties(furrow_cli PROPERTIES OUTPUT_NAME furrow)
target_link_libraries(furrow_cli PRIVATE furrow::furrow Boost::program_options
                      nlohmann_json::nlohmann_json furrow_warnings)
target_compile_definitions(furrow_cli PRIVATE FURROW_VERSION="${PROJECT_VERSION}")
# furrow view's server: Debian's cpp-httplib, a library built with its TLS and compression
# switches, which its pkg-config flags repeat so that the header matches it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(furrow_cli PRIVATE PkgConfig::CPP_HTTPLIB)
# jemalloc as the command's allocator (tools/furrow/malloc_conf.cpp says why), for the
# benchmarks too, so that they measure what the command does; the sanitizers bring their own.
add_library(furrow_allocator INTERFACE)
if(NOT FURROW_SANITIZE)
  find_library(FURROW_JEMALLOC_LIBRARY NAMES jemalloc)
  if(FURROW_JEMALLOC_LIBRARY)
    target_sources(furrow_allocator INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/furrow/malloc_conf.cpp)
    target_link_libraries(furrow_allocator INTERFACE ${FURROW_JEMALLOC_LIBRARY})
  else()
    message(WARNING "jemalloc not found (Debian: libjemalloc-dev, tools/install.sh installs it): "
                    "furrow will use glibc's allocator, whose page faults cost large maps time")
  endif()
endif()
target_link_libraries(furrow_cli PRIVATE furrow_allocator)
install(TARGETS furrow_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Developer tool: regenerates templates/face68.json from ICT-FaceKit (not installed).
add_executable(furrow_make_face_template make_face_template.cpp)
target_link_libraries(furrow_make_face_template PRIVATE furrow::furrow CGAL::CGAL furrow_warnings)
