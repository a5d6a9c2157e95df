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
set(CONFORMOD_MESH_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/meshes"
    CACHE PATH "Folder of real test meshes (MANIFEST.tsv)")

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

# ---- library ---------------------------------------------------------------
file(GLOB_RECURSE CONFORMOD_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(conformod ${CONFORMOD_SOURCES})
add_library(conformod::conformod ALIAS conformod)
# The rigorous energy enclosures analyse every rounding; no fused multiply-adds there (outward_interval.h).
set_source_files_properties(src/solve/lagrange_elements.cpp src/solve/outward_rounding.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(conformod PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(conformod
  PUBLIC Eigen3::Eigen
  PRIVATE CHOLMOD::CHOLMOD CGAL::CGAL PkgConfig::CAIRO SQLite::SQLite3 Threads::Threads nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(conformod PRIVATE -Wall -Wextra -Wswitch)
target_compile_definitions(conformod PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
set_target_properties(conformod PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- command-line tool -----------------------------------------------------
file(GLOB CONFORMOD_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(conformod_cli ${CONFORMOD_CLI_SOURCES})
set_target_properties(conformod_cli PROPERTIES OUTPUT_NAME conformod)
target_link_libraries(conformod_cli PRIVATE conformod nlohmann_json::nlohmann_json CLI11::CLI11)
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
install(TARGETS conformod EXPORT conformodTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS conformod_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/conformod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT conformodTargets NAMESPACE conformod::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/conformod)
install(FILES cmake/FindCHOLMOD.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/conformod)
configure_package_config_file(cmake/conformodConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/conformodConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/conformod)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/conformodConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/conformodConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/conformodConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/conformod)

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
                             CONFORMOD_PYTHON_INSTALL_DIR="${CONFORMOD_PYTHON_INSTALL_DIR}")
endif()

# ---- tests and benchmarks --------------------------------------------------
if(CONFORMOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CONFORMOD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
