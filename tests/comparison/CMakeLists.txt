# pbdwood against fem_reference on one scene, through both command lines (label physics). The test
# itself links neither library: it runs the two programs and reads their summary.json.
add_executable(comparison_tests test_branch_comparison.cpp)
target_link_libraries(comparison_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
  pbdwood_warnings pbdwood_optimise)
target_compile_features(comparison_tests PRIVATE cxx_std_20)
string(JOIN " " pbdwood_comparison_mpiexec mpirun --allow-run-as-root --oversubscribe -np 2)
target_compile_definitions(comparison_tests PRIVATE
  PBDWOOD_EXE="$<TARGET_FILE:pbdwood>"
  PBDWOOD_FEM_EXE="$<TARGET_FILE:fem_reference>"
  PBDWOOD_FEM_MPIEXEC="${pbdwood_comparison_mpiexec}"
  PBDWOOD_COMPARISON_SCENE="${CMAKE_CURRENT_SOURCE_DIR}/branch_curved_pull.json"
  PBDWOOD_COMPARISON_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(comparison_tests pbdwood fem_reference)
add_test(NAME comparison.branch_curved COMMAND comparison_tests)
set_tests_properties(comparison.branch_curved PROPERTIES LABELS "physics;mpi" TIMEOUT 600
  PROCESSORS 2)
