# The tests' environment: under the sanitizers, LeakSanitizer ignores gmsh's own leaks (the
# programs and tests that mesh or read .msh files call it).
set(PBDWOOD_TEST_ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan-suppressions.txt")

# pbdwood tests. Labels: unit (kernels, I/O contract), physics (verification against analytic
# answers; minutes), sweep (convergence studies; `ctest -L sweep`).
add_library(pbdwood_test_support INTERFACE)
target_include_directories(pbdwood_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(pbdwood_test_support INTERFACE
  PBDWOOD_EXECUTABLE="$<TARGET_FILE:pbdwood>"
  PBDWOOD_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

add_executable(test_pbdwood_unit test_global_terms.cpp test_topology.cpp test_kernels.cpp test_batched_kernels.cpp test_colouring.cpp test_free_body.cpp test_cli.cpp test_parallel.cpp test_step.cpp)
target_link_libraries(test_pbdwood_unit PRIVATE pbdwood::core pbdwood_test_support GTest::gtest_main pbdwood_warnings pbdwood_optimise nlohmann_json::nlohmann_json)
add_dependencies(test_pbdwood_unit pbdwood)
gtest_discover_tests(test_pbdwood_unit DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "${PBDWOOD_TEST_ENVIRONMENT}")

add_executable(test_pbdwood_physics test_global_solver.cpp test_topology_solver.cpp test_rod.cpp test_cantilever.cpp test_three_point_bending.cpp test_fracture_cut.cpp test_fracture.cpp
  test_loading_head.cpp)
target_link_libraries(test_pbdwood_physics PRIVATE pbdwood::core pbdwood_test_support GTest::gtest_main pbdwood_warnings pbdwood_optimise)
gtest_discover_tests(test_pbdwood_physics TEST_FILTER -*Sweep* PROPERTIES LABELS physics TIMEOUT 900 DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_pbdwood_physics TEST_FILTER *Sweep* TEST_SUFFIX .sweep PROPERTIES LABELS sweep TIMEOUT 7200 DISCOVERY_TIMEOUT 60)

# The .vtp/.pvd writer, read back with expat (an XML parser independent of the writer).
find_package(EXPAT REQUIRED)
add_executable(test_pbdwood_io test_vtk_writer.cpp)
target_link_libraries(test_pbdwood_io PRIVATE pbdwood::io pbdwood_test_support EXPAT::EXPAT
  GTest::gtest_main pbdwood_warnings pbdwood_optimise)
gtest_discover_tests(test_pbdwood_io PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Mesh preprocessing: reading and checking surfaces, filling them with particles and rods.
add_executable(test_pbdwood_mesh test_surface_mesh.cpp test_fibre_sampling.cpp
  test_sampled_model.cpp test_skeleton_bodies.cpp test_fracture_mesh.cpp)
target_link_libraries(test_pbdwood_mesh PRIVATE pbdwood::mesh pbdwood_test_support
  GTest::gtest_main pbdwood_warnings pbdwood_optimise)
target_link_libraries(test_pbdwood_mesh PRIVATE nlohmann_json::nlohmann_json)
gtest_discover_tests(test_pbdwood_mesh TEST_FILTER -SampledCantilever.*:SkeletonBodies.*
  DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT "${PBDWOOD_TEST_ENVIRONMENT}")
gtest_discover_tests(test_pbdwood_mesh TEST_FILTER SampledCantilever.*:SkeletonBodies.*
  DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics TIMEOUT 600 ENVIRONMENT "${PBDWOOD_TEST_ENVIRONMENT}")
