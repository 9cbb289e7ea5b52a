# Fails if any C++ source of the project differs from what clang-format makes of it.
# cmake -DCLANG_FORMAT=... -DSOURCE_DIR=... -P check_format.cmake
file(GLOB_RECURSE sources
  ${SOURCE_DIR}/wood/*.cpp ${SOURCE_DIR}/wood/*.hpp
  ${SOURCE_DIR}/pbdwood/*.cpp ${SOURCE_DIR}/pbdwood/*.hpp
  ${SOURCE_DIR}/fem_reference/*.cpp ${SOURCE_DIR}/fem_reference/*.hpp
  ${SOURCE_DIR}/tests/*.cpp ${SOURCE_DIR}/tests/*.hpp
  ${SOURCE_DIR}/benchmarks/*.cpp ${SOURCE_DIR}/benchmarks/*.hpp)
execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run -Werror ${sources}
  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "clang-format: sources not formatted (run clang-format -i on them):\n${err}")
endif()
