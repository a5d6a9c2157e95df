find_package(benchmark REQUIRED)
file(GLOB CONFORMOD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${CONFORMOD_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # CHOLMOD directly: bench_solver's stock baseline uses Eigen's CHOLMOD wrapper without conformod's set-up.
  # The solver-tuning interposer: bench_solver compares the tuned and the stock solver in one process.
  target_link_libraries(${name} PRIVATE conformod::core conformod::generators conformod::solver_tuning
    benchmark::benchmark CHOLMOD::CHOLMOD nlohmann_json::nlohmann_json)
  conformod_link_included_layers(${name} ${src})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    CONFORMOD_MESH_DIR="${CONFORMOD_MESH_DIR}" CONFORMOD_CLI_PATH="$<TARGET_FILE:conformod_cli>")
endforeach()
# The exact circle domains of the estimate's test (tests/support/exact_circle_domains.h, header-only).
target_include_directories(bench_circle_domain_coverage PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The coarse-loop domains of the coarse loops' test (tests/support/coarse_loop_domains.h, header-only).
target_include_directories(bench_coarse_loop_coverage PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The planar covers of the bordered hyperbolic lengths' test (tests/support/planar_covers.h, header-only).
target_include_directories(bench_bordered_hyperbolic_coverage PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The sampled smooth surfaces of the sampling uncertainty's test (tests/support/sampled_surfaces.h, header-only).
target_include_directories(bench_sampling_uncertainty PRIVATE ${PROJECT_SOURCE_DIR}/tests)
