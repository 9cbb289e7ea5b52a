# Test suites. Labels: unit (fast, default), physics (verification against analytic answers,
# default), sweep (expensive convergence studies, run with `ctest -L sweep`), mpi.
add_subdirectory(wood)
add_subdirectory(pbdwood)
if(PBDWOOD_BUILD_FEM)
  add_subdirectory(fem_reference)
  add_subdirectory(comparison)
endif()
add_subdirectory(paraview)
add_subdirectory(package)

# The sources follow .clang-format (clang-format 14, Debian 12): a test, so that CI keeps it so.
find_program(PBDWOOD_CLANG_FORMAT NAMES clang-format clang-format-14)
if(PBDWOOD_CLANG_FORMAT)
  add_test(NAME format.clang_format
    COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${PBDWOOD_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  set_tests_properties(format.clang_format PROPERTIES LABELS unit)
endif()
