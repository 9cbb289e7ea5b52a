# Google Benchmark targets (speed is measured here, never in tests). Run:
#   build/benchmarks/bench_pbdwood --benchmark_counters_tabular=true
if(PBDWOOD_BUILD_BENCHMARKS)
  add_executable(bench_pbdwood bench_pbdwood.cpp)
  target_link_libraries(bench_pbdwood PRIVATE pbdwood::core benchmark::benchmark pbdwood_warnings
    pbdwood_optimise)
  # Mesh preprocessing, surface to model: build/benchmarks/bench_prep
  add_executable(bench_prep bench_prep.cpp)
  target_link_libraries(bench_prep PRIVATE pbdwood::mesh benchmark::benchmark pbdwood_warnings
    pbdwood_optimise)
  target_compile_definitions(bench_prep PRIVATE PBDWOOD_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endif()

# The FE reference on the example cantilever, ~1 M DoFs by default (an MPI driver, not a Google
# Benchmark: one collective run is the unit of measurement). Run:
#   mpirun -np 2 build/benchmarks/bench_fem_reference [--cells NX NY NZ] [-log_view]
# Also built without PBDWOOD_BUILD_BENCHMARKS when the tests are: the default suite's
# fem.bench_smoke (tests/fem_reference/CMakeLists.txt) runs it on a small mesh.
if(PBDWOOD_BUILD_FEM)
  include(${PROJECT_SOURCE_DIR}/fem_reference/cmake/pbdwood_fem_deal_ii.cmake)
  add_executable(bench_fem_reference bench_fem_reference.cpp)
  pbdwood_fem_setup_target(bench_fem_reference)
  # fem_test_scenes.hpp: the Timoshenko formula the FE tests verify against.
  target_include_directories(bench_fem_reference PRIVATE ${PROJECT_SOURCE_DIR}/tests/fem_reference)
  target_compile_definitions(bench_fem_reference PRIVATE
    PBDWOOD_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  target_link_libraries(bench_fem_reference pbdwood::fem pbdwood_warnings pbdwood_optimise)
  if(PBDWOOD_BUILD_BENCHMARKS AND PBDWOOD_BUILD_TESTS)
    set(PBDWOOD_BENCH_MPIEXEC mpirun --allow-run-as-root --oversubscribe)
    # The benchmark itself (label bench, not in the default suite): 1 and 2 ranks, 983 367 DoFs.
    add_test(NAME fem.bench_1rank COMMAND ${PBDWOOD_BENCH_MPIEXEC} -np 1
             $<TARGET_FILE:bench_fem_reference> --check-timoshenko 0.01)
    add_test(NAME fem.bench_2ranks COMMAND ${PBDWOOD_BENCH_MPIEXEC} -np 2
             $<TARGET_FILE:bench_fem_reference> --check-timoshenko 0.01)
    set_tests_properties(fem.bench_1rank fem.bench_2ranks PROPERTIES LABELS "bench" TIMEOUT 1800
                         RUN_SERIAL TRUE)
  endif()
endif()
