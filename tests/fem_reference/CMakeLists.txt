# Tests of the deal.II FE reference. Labels: fem on all; unit (fast checks), physics
# (verification against analytic answers), mpi (2 ranks), sweep (refinement studies, slow, not in
# the default run: `ctest -L sweep`).
include(${CMAKE_CURRENT_SOURCE_DIR}/../../fem_reference/cmake/pbdwood_fem_deal_ii.cmake)
set(PBDWOOD_FEM_MPIEXEC mpirun --allow-run-as-root --oversubscribe -np 2)

add_library(pbdwood_fem_gtest_main OBJECT mpi_gtest_main.cpp)
pbdwood_fem_setup_target(pbdwood_fem_gtest_main)
target_link_libraries(pbdwood_fem_gtest_main GTest::gtest)

function(pbdwood_fem_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:pbdwood_fem_gtest_main>)
  pbdwood_fem_setup_target(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} pbdwood::fem GTest::gtest pbdwood_warnings)
endfunction()

pbdwood_fem_test(fem_unit_tests test_voigt.cpp)
add_test(NAME fem.unit COMMAND fem_unit_tests)
set_tests_properties(fem.unit PROPERTIES LABELS "fem;unit" TIMEOUT 60)

pbdwood_fem_test(fem_verification_tests test_verification.cpp)
add_test(NAME fem.verification COMMAND fem_verification_tests)
set_tests_properties(fem.verification PROPERTIES LABELS "fem;physics" TIMEOUT 120)

pbdwood_fem_test(fem_cantilever_tests test_cantilever.cpp)
add_test(NAME fem.cantilever COMMAND fem_cantilever_tests --gtest_filter=Cantilever.*)
set_tests_properties(fem.cantilever PROPERTIES LABELS "fem;physics" TIMEOUT 120)
# Refinement sweep: 2, 4, 8 cells through the depth (PBDWOOD_FEM_SWEEP_16=1 adds 16, ~1 M DoFs).
add_test(NAME fem.cantilever_sweep
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_cantilever_tests> --gtest_filter=CantileverSweep.*)
set_tests_properties(fem.cantilever_sweep PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 1800)

pbdwood_fem_test(fem_parallel_tests test_parallel.cpp)
add_test(NAME fem.parallel COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_parallel_tests>)
set_tests_properties(fem.parallel PROPERTIES LABELS "fem;mpi;physics" TIMEOUT 120)

add_executable(fem_cli_tests test_cli.cpp)
target_link_libraries(fem_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json pbdwood_warnings)
target_compile_features(fem_cli_tests PRIVATE cxx_std_20)
target_compile_definitions(fem_cli_tests PRIVATE
  PBDWOOD_FEM_REFERENCE_EXE="$<TARGET_FILE:fem_reference>"
  PBDWOOD_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
add_dependencies(fem_cli_tests fem_reference)
add_test(NAME fem.cli COMMAND fem_cli_tests)
set_tests_properties(fem.cli PROPERTIES LABELS "fem;unit" TIMEOUT 120)
# The example scene distributed over 2 ranks through the command line.
add_test(NAME fem.cli_mpi
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_reference> run
          ${CMAKE_CURRENT_SOURCE_DIR}/../../scenes/spruce-cantilever.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_mpi_out)
set_tests_properties(fem.cli_mpi PROPERTIES LABELS "fem;mpi" TIMEOUT 120)

# Continuum damage: one-element laws and dissipation.
pbdwood_fem_test(fem_damage_tests test_damage.cpp)
add_test(NAME fem.damage COMMAND fem_damage_tests --gtest_filter=Damage.*)
set_tests_properties(fem.damage PROPERTIES LABELS "fem;physics" TIMEOUT 120)

# Notched three-point bend (issue 3): elastic rollers and cutout in the default suite (~5 s); the
# damage run of the coarse mesh past the peak (~3 min) with label sweep. The h, h/2, h/4 study
# (hours) is a DISABLED_ test: --gtest_also_run_disabled_tests --gtest_filter=NotchedBeamSweep.*
pbdwood_fem_test(fem_notched_beam_tests test_notched_beam.cpp)
target_compile_definitions(fem_notched_beam_tests PRIVATE
  PBDWOOD_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
add_test(NAME fem.notched_beam COMMAND fem_notched_beam_tests --gtest_filter=NotchedBeam.*)
set_tests_properties(fem.notched_beam PROPERTIES LABELS "fem;physics" TIMEOUT 60)
add_test(NAME fem.notched_beam_sweep
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_notched_beam_tests> --gtest_filter=NotchedBeamSweep.*)
set_tests_properties(fem.notched_beam_sweep PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 3600)
