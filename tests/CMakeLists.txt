find_package(GTest REQUIRED)
include(GoogleTest)
# One executable per tests/test_*.cpp; shared helpers live in tests/support/.
file(GLOB CONFORMOD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
file(GLOB CONFORMOD_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
# `serve` exists only in a CLI built with the viewer (the sanitized suite's is not).
if(NOT CONFORMOD_VIEWER)
  list(REMOVE_ITEM CONFORMOD_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_serve.cpp)
endif()
add_library(conformod_test_support STATIC ${CONFORMOD_TEST_SUPPORT})
target_link_libraries(conformod_test_support PUBLIC conformod::core conformod::generators GTest::gtest
  nlohmann_json::nlohmann_json)
target_include_directories(conformod_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(conformod_test_support PUBLIC
  CONFORMOD_MESH_DIR="${CONFORMOD_MESH_DIR}"
  CONFORMOD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CONFORMOD_CLI_PATH="$<TARGET_FILE:conformod_cli>"
  CONFORMOD_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# Each test links core, the generators and the layers whose headers it includes; and the solver-tuning interposer,
# with the tuning on (CONFORMOD_SOLVER_TUNING=1) as in the CLI: the suite's time is the tuned solver's.
# The tests' own code (meshes of a few thousand vertices, the checks) is compiled with less optimization than the
# library it checks: -O1 instead of -O3 in Release (about a third less compile time, no measurable test time), -O0
# under the sanitizers (half the compile time of -O1, and nothing of the tests' code optimized away from the checks).
# The library, the CLI and the support code keep the build type's flags.
if(CONFORMOD_SANITIZE)
  set(CONFORMOD_TEST_OPTIMIZATION -O0)
elseif(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(CONFORMOD_TEST_OPTIMIZATION -O1)
endif()
# One precompiled header for every test executable (gtest and Eigen, parsed in each test source otherwise): built
# once by conformod_test_pch, which has the tests' flags, and reused by each test (-15 % of a test's ASan compile).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp "")
add_library(conformod_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
target_compile_options(conformod_test_pch PRIVATE ${CONFORMOD_TEST_OPTIMIZATION})
target_link_libraries(conformod_test_pch PRIVATE conformod_test_support conformod::solver_tuning GTest::gtest_main)
target_precompile_headers(conformod_test_pch PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/SparseCore> <cmath> <string>
  <vector>)
foreach(src ${CONFORMOD_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${CONFORMOD_TEST_OPTIMIZATION})
  target_link_libraries(${name} PRIVATE conformod_test_support conformod::solver_tuning GTest::gtest_main)
  target_precompile_headers(${name} REUSE_FROM conformod_test_pch)
  conformod_link_included_layers(${name} ${src})
  add_dependencies(${name} conformod_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT CONFORMOD_SOLVER_TUNING=1)
endforeach()

# ctest -j starts the tests with the largest recorded cost first. A fresh build folder has no record, so the tests
# would start in file order, and the longest ones (test_real_scans, test_yamabe_flow) last, leaving one core idle for
# a minute at the end under ASan. ctest_costs.txt seeds the record (ctest's format: name, runs, seconds under ASan; the Release-only
# tests at 3x their Release seconds, so one order suits both builds); ctest rewrites it with the measured times.
if(NOT EXISTS ${CMAKE_BINARY_DIR}/Testing/Temporary/CTestCostData.txt)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/ctest_costs.txt ${CMAKE_BINARY_DIR}/Testing/Temporary/CTestCostData.txt
                 COPYONLY)
endif()

# `cmake --install` + find_package(conformod) from a separate project (Release build only: the sanitizer
# build's flags would have to be repeated in the consumer).
if(NOT CONFORMOD_SANITIZE)
  add_test(NAME InstallAndFindPackage COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
  set_tests_properties(InstallAndFindPackage PROPERTIES TIMEOUT 300)
endif()

# No function in src/, cli/ or python/ over 120 lines (a brace-matching scan; the allowed list names the exceptions).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME FunctionLength COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/support/function_lengths.py
    --limit 120 --allow ${CMAKE_CURRENT_SOURCE_DIR}/support/function_length_allowed.txt ${CMAKE_SOURCE_DIR} src cli python)
  add_test(NAME SourceScans COMMAND ${Python3_EXECUTABLE} -m unittest -v test_function_lengths
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/support)
  set_tests_properties(SourceScans PROPERTIES ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
  # The library names request fields, never a command-line flag: no string literal in src/ or include/ says `--x`.
  add_test(NAME LibraryNamesNoFlag COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/support/flag_names_in_library.py ${CMAKE_SOURCE_DIR} src include)
endif()

# The Python module's tests (stdlib unittest), with the module just built on PYTHONPATH.
if(TARGET conformod_python)
  add_test(NAME Python.conformod COMMAND ${Python3_EXECUTABLE} -m unittest -v test_conformod
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.conformod PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CONFORMOD_PYTHON_PACKAGE_DIR};CONFORMOD_MESH_DIR=${CONFORMOD_MESH_DIR};PYTHONDONTWRITEBYTECODE=1")
  # The shape layer and the Dask indexer (LocalCluster, and a real scheduler + two workers, one SIGKILLed):
  # CI=true turns a missing python3-distributed into a failure instead of a skip. The workers get the CLI's solver
  # settings (tuning on, OpenBLAS on one thread), so their rows equal the CLI's bit for bit (docs/performance.md "Solver tuning").
  # The solver-tuning switch, and whether the extension defines GOMP_parallel: its default build only with the CMake
  # option, its inlining build (loaded when CONFORMOD_SOLVER_TUNING=1 at import, as for the Dask workers) always.
  if(CONFORMOD_PYTHON_SOLVER_TUNING)
    set(expect_inline 1)
  else()
    set(expect_inline 0)
  endif()
  add_test(NAME Python.solver_tuning COMMAND ${Python3_EXECUTABLE} -m unittest -v test_solver_tuning
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.solver_tuning PROPERTIES TIMEOUT 120 ENVIRONMENT
    "PYTHONPATH=${CONFORMOD_PYTHON_PACKAGE_DIR};CONFORMOD_EXPECT_INLINE_OPENMP=${expect_inline};PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME Python.gomp_parallel_export COMMAND ${CMAKE_COMMAND} -DEXPECT=${expect_inline}
    -DMODULE=$<TARGET_FILE:conformod_python> -DINLINE_MODULE=$<TARGET_FILE:conformod_python_inline_openmp>
    -DCLI=$<TARGET_FILE:conformod_cli>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gomp_export.cmake)
  # pip install / pip wheel through setup.py's CMake build_ext, reusing this build folder's module (a few seconds;
  # a fresh build without CONFORMOD_CMAKE_BUILD_DIR compiles the library again, see docs/python.md).
  add_test(NAME Python.pip_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/pip_install.sh ${Python3_EXECUTABLE}
           ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Python.pip_install PROPERTIES TIMEOUT 300)
  foreach(suite shape dask results hostile_input)
    add_test(NAME Python.${suite} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_${suite}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${suite} PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CONFORMOD_PYTHON_PACKAGE_DIR};CONFORMOD_CLI=$<TARGET_FILE:conformod_cli>;PYTHONDONTWRITEBYTECODE=1;CONFORMOD_SOLVER_TUNING=1;OPENBLAS_NUM_THREADS=1")
  endforeach()
endif()

# The viewer in headless Chromium (viewer/test/browser.test.mjs; Release suite only: the browser, not the CLI, is
# what it exercises, and under ASan it would only be slower). Skipped (exit 77) without Chromium unless CI=true.
if(CONFORMOD_VIEWER AND NOT CONFORMOD_SANITIZE)
  add_test(NAME Viewer.browser
           COMMAND ${CONFORMOD_NODE} --test-reporter=spec ${PROJECT_SOURCE_DIR}/viewer/test/browser.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/viewer)
  set_tests_properties(Viewer.browser PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "CONFORMOD_CLI=$<TARGET_FILE:conformod_cli>;CONFORMOD_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/viewer")
endif()
