cmake_minimum_required(VERSION 3.25)
project(conformod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CONFORMOD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CONFORMOD_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CONFORMOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python module is left out of sanitizer builds (the interpreter would need the sanitizer runtime preloaded).
option(CONFORMOD_BUILD_PYTHON "Build the Python module (pybind11 + NumPy)" ON)
# `conformod view` / `serve`: the HTML viewer (viewer/), bundled with node + npm at build time, and cpp-httplib.
option(CONFORMOD_VIEWER "Build the interactive HTML viewer into the CLI (needs node, npm, cpp-httplib)" ON)
# Unity batches of the library's sources (and the Python bindings'): each source re-parses Eigen (~2.5 CPU s) and
# re-instantiates and optimizes the same Eigen/std templates; a batch does that once (docs/tests.md "Time of make test").
# A name clash between two sources' anonymous namespaces is a compile error: rename one, or turn this off to find it.
option(CONFORMOD_UNITY_BUILD "Compile the library's sources in unity batches" ON)
set(CONFORMOD_UNITY_BATCH_SIZE 8 CACHE STRING "Sources per unity batch of a library")
set(CONFORMOD_MESH_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data/meshes"
    CACHE PATH "Folder of real test meshes (MANIFEST.tsv; the repository's data/meshes by default)")

if(CONFORMOD_SANITIZE)
  # -O1 -g1 (line tables only) after the build type's flags: half the compile time of -O2 -g for the
  # CGAL/Eigen-heavy sources (generators.cpp 66 -> 35 s), still with file:line in sanitizer reports.
  add_compile_options(-O1 -g1)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# ---- libraries, one per layer -----------------------------------------------
# conformod::core        mesh, geometry, solve, invariants, errors (Eigen + CHOLMOD)
# conformod::generators  the test surfaces with known answers, src/mesh/*generators.cpp (CGAL's 2D mesher)
# conformod::shape       descriptors, distances, the SQLite index (SQLite)
# conformod::io          between the libraries and the front ends: the mesh loader and one JSON codec per type
#                        (ModuleReport, ShapeDescriptor, IndexEntry, ShapeComparison; nlohmann-json)
# conformod::render      pictures and textures (Cairo)
# conformod::solver_tuning  the GOMP_parallel interposer (an object file; docs/performance.md "Solver tuning")
# conformod::conformod   all five libraries, for existing users
# Folders are globbed, so new files land in their layer's library.
function(conformod_unity target)
  if(CONFORMOD_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${CONFORMOD_UNITY_BATCH_SIZE})
  endif()
endfunction()
function(conformod_library name)
  add_library(conformod_${name} STATIC ${ARGN})
  add_library(conformod::${name} ALIAS conformod_${name})
  set_target_properties(conformod_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_compile_options(conformod_${name} PRIVATE -Wall -Wextra -Wswitch)
  target_compile_definitions(conformod_${name} PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
  conformod_unity(conformod_${name})
endfunction()

file(GLOB CONFORMOD_GENERATOR_SOURCES CONFIGURE_DEPENDS src/mesh/*generators.cpp)
file(GLOB CONFORMOD_CORE_SOURCES CONFIGURE_DEPENDS
  src/*.cpp src/mesh/*.cpp src/geometry/*.cpp src/solve/*.cpp src/invariants/*.cpp)
list(REMOVE_ITEM CONFORMOD_CORE_SOURCES ${CONFORMOD_GENERATOR_SOURCES})
file(GLOB CONFORMOD_SHAPE_SOURCES CONFIGURE_DEPENDS src/shape/*.cpp)
file(GLOB CONFORMOD_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
file(GLOB CONFORMOD_RENDER_SOURCES CONFIGURE_DEPENDS src/render/*.cpp)

conformod_library(core ${CONFORMOD_CORE_SOURCES})
# The rigorous energy enclosures analyse every rounding; no fused multiply-adds there (outward_interval.h).
# (Compiled on their own, outside the unity batches, so the flag stays theirs.)
set_source_files_properties(src/solve/lagrange_elements.cpp src/solve/outward_rounding.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(conformod_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(conformod_core PUBLIC Eigen3::Eigen PRIVATE CHOLMOD::CHOLMOD Threads::Threads ${CMAKE_DL_LIBS})

conformod_library(generators ${CONFORMOD_GENERATOR_SOURCES})
target_link_libraries(conformod_generators PUBLIC conformod_core PRIVATE CGAL::CGAL)

conformod_library(shape ${CONFORMOD_SHAPE_SOURCES})
target_link_libraries(conformod_shape PUBLIC conformod_core
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json Threads::Threads)

conformod_library(io ${CONFORMOD_IO_SOURCES})
target_link_libraries(conformod_io PUBLIC conformod_shape conformod_core nlohmann_json::nlohmann_json)

conformod_library(render ${CONFORMOD_RENDER_SOURCES})
target_link_libraries(conformod_render PUBLIC conformod_core PRIVATE PkgConfig::CAIRO)

# Linked (as an object, so the linker keeps it) into the CLI, the tests and the benchmarks; into the Python module
# only with CONFORMOD_PYTHON_SOLVER_TUNING. Defining GOMP_parallel takes over libgomp's entry point for the process.
add_library(conformod_solver_tuning OBJECT src/solve/interposer/gomp_parallel.cpp)
add_library(conformod::solver_tuning ALIAS conformod_solver_tuning)
set_target_properties(conformod_solver_tuning PROPERTIES EXPORT_NAME solver_tuning POSITION_INDEPENDENT_CODE ON)
target_compile_options(conformod_solver_tuning PRIVATE -Wall -Wextra)
target_link_libraries(conformod_solver_tuning PUBLIC conformod_core ${CMAKE_DL_LIBS})

add_library(conformod INTERFACE)
add_library(conformod::conformod ALIAS conformod)
target_link_libraries(conformod INTERFACE conformod_core conformod_generators conformod_shape conformod_io conformod_render)

# ---- command-line tool -----------------------------------------------------
file(GLOB CONFORMOD_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(conformod_cli ${CONFORMOD_CLI_SOURCES})
# One unity batch per ~5 CLI sources: every CLI source includes CLI11 and nlohmann-json (header-only), whose parse and
# instantiation are most of each one's compile time (14 sources: 260 -> ~90 CPU s in Release, 2.7x that under ASan).
set_target_properties(conformod_cli PROPERTIES OUTPUT_NAME conformod UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
target_link_libraries(conformod_cli PRIVATE conformod_core conformod_generators conformod_shape conformod_io conformod_render
  conformod_solver_tuning nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_options(conformod_cli PRIVATE -Wall -Wextra)
target_compile_definitions(conformod_cli PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
if(CONFORMOD_VIEWER)
  include(cmake/Viewer.cmake)
  target_link_libraries(conformod_cli PRIVATE conformod_viewer_page PkgConfig::HTTPLIB)
  add_dependencies(conformod_cli conformod_viewer_bundle)
  target_compile_definitions(conformod_cli PRIVATE CONFORMOD_VIEWER=1)
else()
  target_compile_definitions(conformod_cli PRIVATE CONFORMOD_VIEWER=0)
endif()

# ---- install + package config ----------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CONFORMOD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/conformod)
# One export set per component, so find_package(conformod COMPONENTS core) needs only core's dependencies.
foreach(component core generators shape io render)
  set(targets conformod_${component})
  if(component STREQUAL "core")
    list(APPEND targets conformod_solver_tuning)
  endif()
  install(TARGETS ${targets} EXPORT conformod-${component}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/conformod)
  install(EXPORT conformod-${component} NAMESPACE conformod:: FILE conformod-${component}-targets.cmake
    DESTINATION ${CONFORMOD_CMAKE_DIR})
endforeach()
install(TARGETS conformod_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/conformod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES cmake/FindCHOLMOD.cmake DESTINATION ${CONFORMOD_CMAKE_DIR})
configure_package_config_file(cmake/conformodConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/conformodConfig.cmake
  INSTALL_DESTINATION ${CONFORMOD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/conformodConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/conformodConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/conformodConfigVersion.cmake
  DESTINATION ${CONFORMOD_CMAKE_DIR})

# ---- Python module ---------------------------------------------------------
if(CONFORMOD_BUILD_PYTHON AND NOT CONFORMOD_SANITIZE)
  # Debian's interpreter is the one python3-numpy and pybind11-dev are built for; prefer it over e.g. pyenv shims.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
  # `index add --scheduler` runs the package's conformod.dask with this interpreter (cli/distributed_add.cpp).
  target_compile_definitions(conformod_cli PRIVATE CONFORMOD_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}"
    CONFORMOD_PYTHON_INSTALL_DIR="$<IF:$<BOOL:${CONFORMOD_PYTHON_SITE}>,${CONFORMOD_PYTHON_SITE},${CONFORMOD_PYTHON_VERSIONED_DIR}>")
endif()

# ---- tests and benchmarks --------------------------------------------------
# Tests and benchmarks link core (and the generators) and, on top, the layers whose headers their source includes.
function(conformod_link_included_layers target source)
  file(READ ${source} code)
  foreach(layer shape io render)
    if(code MATCHES "conformod/${layer}/")
      target_link_libraries(${target} PRIVATE conformod::${layer})
    endif()
  endforeach()
  # shape/module_json.h and shape/shape_json.h forward to the io layer's codecs.
  if(code MATCHES "conformod/shape/(module|shape)_json.h")
    target_link_libraries(${target} PRIVATE conformod::io)
  endif()
endfunction()

if(CONFORMOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CONFORMOD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
