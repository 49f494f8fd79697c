cmake_minimum_required(VERSION 3.25)
project(furrow VERSION 0.1.0 DESCRIPTION "Facial expression wrinkle transfer on OpenCL"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FURROW_BUILD_TESTS "Build the doctest suite (run by ctest)" ON)
option(FURROW_BUILD_BENCHMARKS "Build benchmarks/ (needs OpenCV)" OFF)
set(FURROW_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")
option(FURROW_FUZZ "Build the libFuzzer targets of tests/fuzz (clang), with the whole build \
instrumented for their coverage; meant beside FURROW_SANITIZE=address,undefined" OFF)
option(FURROW_LINE_TABLES "Debug information of line tables only (a sanitizer's reports need no \
more, and the full -g of the sanitizer build is 2.5 GB of disk)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)

if(FURROW_SANITIZE)
  add_compile_options(-fsanitize=${FURROW_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FURROW_SANITIZE})
endif()
if(FURROW_LINE_TABLES)
  # After the build type's -g on the command line, so it is the one that counts.
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-gline-tables-only)
  else()
    add_compile_options(-g1)
  endif()
endif()
if(FURROW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FURROW_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library; only the fuzz targets link its main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(OpenCL REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CGAL CONFIG REQUIRED)
find_package(Eigen3 3.3 CONFIG REQUIRED)
# CHOLMOD (SuiteSparse) factors the flattening's system supernodally, ordered by its own AMD
# and METIS, with dense blocks through BLAS (OpenBLAS here) where Eigen's simplicial LDL^T goes
# column by column: a 1M-vertex face flattens in 31 s instead of 81 (README "Benchmarks").
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)

# Warnings for our own targets only.
add_library(furrow_warnings INTERFACE)
target_compile_options(furrow_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-ignored-attributes)

# kernels/*.cl embedded as byte arrays (cmake/embed_kernels.cmake).
set(FURROW_KERNELS
  kernels/smoke.cl
  kernels/common.cl
  kernels/quaternion.cl
  kernels/blur.cl
  kernels/box_blur.cl
  kernels/quaternion_ops.cl
  kernels/gather.cl
)
set(FURROW_EMBEDDED_KERNELS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp)
set(_kernel_paths)
foreach(k IN LISTS FURROW_KERNELS)
  list(APPEND _kernel_paths ${CMAKE_CURRENT_SOURCE_DIR}/${k})
endforeach()
string(REPLACE ";" "|" _kernel_arg "${_kernel_paths}")
add_custom_command(
  OUTPUT ${FURROW_EMBEDDED_KERNELS_CPP}
  COMMAND ${CMAKE_COMMAND} -DKERNELS=${_kernel_arg} -DOUTPUT=${FURROW_EMBEDDED_KERNELS_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${_kernel_paths} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

function(furrow_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(furrow_${name} STATIC ${L_SOURCES})
  add_library(furrow::${name} ALIAS furrow_${name})
  set_target_properties(furrow_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(furrow_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(furrow_${name} PUBLIC ${L_PUBLIC_DEPS} PRIVATE ${L_PRIVATE_DEPS}
                        $<BUILD_INTERFACE:furrow_warnings>)
endfunction()

# Layers, bottom up (docs/architecture.md "Layers"): dependencies point down the table.
furrow_layer(opencl
  SOURCES src/opencl/cl_error.cpp src/opencl/fault_injection.cpp src/opencl/device.cpp src/opencl/runtime.cpp src/opencl/kernel_source.cpp
          src/opencl/program_cache.cpp ${FURROW_EMBEDDED_KERNELS_CPP}
  PUBLIC_DEPS OpenCL::OpenCL
  PRIVATE_DEPS Threads::Threads)
target_compile_definitions(furrow_opencl PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_TARGET_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
target_compile_definitions(furrow_opencl PRIVATE FURROW_VERSION="${PROJECT_VERSION}")

furrow_layer(graph
  SOURCES src/graph/task_graph.cpp src/graph/buffer_pool.cpp src/graph/executor.cpp
          src/graph/trace.cpp src/graph/host_span.cpp src/graph/host_trace.cpp
  PUBLIC_DEPS furrow_opencl
  PRIVATE_DEPS nlohmann_json::nlohmann_json Threads::Threads)

furrow_layer(map
  SOURCES src/map/map.cpp src/map/atomic_file.cpp src/map/output_folder.cpp
          src/map/exr_channels.cpp src/map/exr_header.cpp src/map/exr_compression.cpp
          src/map/exr_io.cpp src/map/exr_row_reader.cpp src/map/exr_tile_writer.cpp
          src/map/image_io.cpp src/map/input_limits.cpp src/map/content_hash.cpp
          src/map/map_info.cpp src/map/sparse_map.cpp src/map/tile_grid.cpp src/map/free_memory.cpp
          src/map/content_check.cpp
  PRIVATE_DEPS OpenEXR::OpenEXR Imath::Imath PNG::PNG JPEG::JPEG OpenSSL::Crypto)

furrow_layer(ops
  SOURCES src/ops/op_options.cpp src/ops/tuning_profile.cpp src/ops/support.cpp src/ops/target.cpp
          src/ops/tile_io.cpp src/ops/tile_chain.cpp
          src/ops/blur.cpp
          src/ops/quaternion_ops.cpp src/ops/quaternion_log_maps.cpp src/ops/quaternion_log_ops.cpp
          src/ops/height_to_normals.cpp src/ops/gather.cpp
  PUBLIC_DEPS furrow_opencl furrow_graph furrow_map
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# The default face template, embedded (cmake/embed_text.cmake).
set(FURROW_FACE68_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/face68_json.cpp)
add_custom_command(
  OUTPUT ${FURROW_FACE68_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/templates/face68.json
          -DOUTPUT=${FURROW_FACE68_CPP} -DSYMBOL=g_face68_json -DNAMESPACE=furrow::mesh::detail
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/templates/face68.json ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the default face template"
  VERBATIM)

# CGAL and Eigen stay inside src/mesh/*.cpp (a few files), so that a clean build stays quick.
furrow_layer(mesh
  SOURCES src/mesh/mesh.cpp src/mesh/mesh_triangulate.cpp src/mesh/mesh_io.cpp
          src/mesh/polygon_soup_io.cpp src/mesh/ply_header.cpp src/mesh/off_reader.cpp src/mesh/gltf_io.cpp src/mesh/vertex_weld.cpp src/mesh/gltf_writer.cpp src/mesh/face_template.cpp
          src/mesh/surface_point.cpp src/mesh/landmarks.cpp src/mesh/align.cpp src/mesh/disk_parameterize.cpp
          src/mesh/template_overlay.cpp src/mesh/pocket_cut.cpp src/mesh/bake.cpp src/mesh/texel_binding.cpp src/mesh/atlas_taps.cpp src/mesh/deformation_transfer.cpp
          src/mesh/correspondence.cpp src/mesh/correspondence_check.cpp src/mesh/correspondence_io.cpp src/mesh/patch_parameterize.cpp
          src/mesh/blend_fit.cpp src/mesh/mikktspace.cpp src/mesh/tangent_space_map.cpp
          src/mesh/smooth.cpp src/mesh/large_scale.cpp src/mesh/udim.cpp
          ${FURROW_FACE68_CPP}
  PUBLIC_DEPS furrow_map
  PRIVATE_DEPS CGAL::CGAL Eigen3::Eigen tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF
               nlohmann_json::nlohmann_json Threads::Threads ${CHOLMOD_LIBRARY})
target_include_directories(furrow_mesh PRIVATE ${CHOLMOD_INCLUDE_DIR})

# CGAL's parameterization solves through Eigen.
target_compile_definitions(furrow_mesh PRIVATE CGAL_EIGEN3_ENABLED)
# CGAL 5.5's Eigen_sparse_matrix(rows, columns) reads its bool m_is_symmetric before setting it
# (a precondition check only); smooth_shape builds one, so UBSan's bool check is off there alone.
if(FURROW_SANITIZE MATCHES "undefined")
  set_source_files_properties(src/mesh/smooth.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=bool)
endif()

# The viewer's page and the three.js modules it imports (furrow view, pipeline/viewer.hpp),
# embedded from web/ where tools/install.sh installed its npm packages; without them furrow has
# no viewer and says so.
set(_three ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/three)
set(FURROW_VIEWER_FILES
    index.html=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer/index.html
    viewer.js=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer/viewer.js
    three.module.js=${_three}/build/three.module.js
    three.core.js=${_three}/build/three.core.js
    three.LICENSE.txt=${_three}/LICENSE
    addons/loaders/GLTFLoader.js=${_three}/examples/jsm/loaders/GLTFLoader.js
    addons/controls/OrbitControls.js=${_three}/examples/jsm/controls/OrbitControls.js
    addons/utils/BufferGeometryUtils.js=${_three}/examples/jsm/utils/BufferGeometryUtils.js
    addons/utils/SkeletonUtils.js=${_three}/examples/jsm/utils/SkeletonUtils.js)
if(EXISTS ${_three}/build/three.module.js)
  set(FURROW_VIEWER_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_files.cpp)
  set(_viewer_deps)
  foreach(_entry IN LISTS FURROW_VIEWER_FILES)
    string(REGEX REPLACE "^[^=]*=" "" _path "${_entry}")
    list(APPEND _viewer_deps ${_path})
  endforeach()
  string(REPLACE ";" "|" _viewer_arg "${FURROW_VIEWER_FILES}")
  add_custom_command(
    OUTPUT ${FURROW_VIEWER_CPP}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${FURROW_VIEWER_CPP} -DFUNCTION=viewer_files
            -DNAMESPACE=furrow::pipeline "-DFILES=${_viewer_arg}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${_viewer_deps} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding the viewer and three.js"
    VERBATIM)
else()
  message(STATUS "web/node_modules/three is absent: furrow is built without its viewer")
  set(FURROW_VIEWER_CPP ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline/viewer_files_none.cpp)
endif()

furrow_layer(pipeline
  SOURCES src/pipeline/gather_views.cpp src/pipeline/extract.cpp src/pipeline/detail_file.cpp src/pipeline/extract_files.cpp
          src/pipeline/transfer.cpp src/pipeline/frame_details.cpp src/pipeline/frame_steps.cpp src/pipeline/frame_graph.cpp
          src/pipeline/names.cpp src/pipeline/sequence.cpp src/pipeline/sparse_details.cpp src/pipeline/preview.cpp src/pipeline/trace_picture.cpp src/pipeline/frame_output.cpp
          src/pipeline/synth.cpp src/pipeline/metrics.cpp src/pipeline/tune.cpp
          src/pipeline/face_placement.cpp src/pipeline/sequence_input.cpp src/pipeline/render.cpp
          src/pipeline/examples.cpp src/pipeline/large_scale.cpp src/pipeline/job.cpp src/pipeline/run_job.cpp
          src/pipeline/evaluation.cpp src/pipeline/demo.cpp src/pipeline/sculpt_evaluation.cpp
          src/pipeline/baked_maps_files.cpp src/pipeline/frame_record.cpp src/pipeline/job_fingerprint.cpp src/pipeline/setup_cache.cpp src/pipeline/batch.cpp src/pipeline/binding_file.cpp src/pipeline/engine_pack.cpp src/pipeline/viewer.cpp ${FURROW_VIEWER_CPP}
  PUBLIC_DEPS furrow_ops furrow_mesh
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(furrow_pipeline PRIVATE FURROW_VERSION="${PROJECT_VERSION}")

add_library(furrow INTERFACE)
add_library(furrow::furrow ALIAS furrow)
target_link_libraries(furrow INTERFACE furrow_opencl furrow_graph furrow_map furrow_ops furrow_mesh
                      furrow_pipeline)

add_subdirectory(tools)

if(FURROW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FURROW_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Install: the executable, the public headers and a CMake package (find_package(furrow)).
install(TARGETS furrow furrow_opencl furrow_graph furrow_map furrow_ops furrow_mesh furrow_pipeline
  EXPORT furrowTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/furrow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT furrowTargets NAMESPACE furrow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/furrow)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/furrowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/furrowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/furrow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/furrowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/furrowConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/furrowConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/furrow)
