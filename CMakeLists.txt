cmake_minimum_required(VERSION 3.25)
project(pbdwood VERSION 0.1.0 LANGUAGES C CXX)

# Everything is configured per target; nothing here sets global compile flags.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PBDWOOD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PBDWOOD_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(PBDWOOD_BUILD_FEM "Build the deal.II FE reference (fem_reference/)" ON)
option(PBDWOOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PBDWOOD_NATIVE "Optimise for the build machine (-march=native); off so binaries are portable" OFF)
option(PBDWOOD_FUZZ "Build only the scene library and its libFuzzer target (tests/fuzz/), under ASan + UBSan; needs Clang" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(cmake/pbdwood_options.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# k-d tree of the sampled fibre fields (wood/fibre_samples.cpp); header-only, private to wood.
find_package(nanoflann REQUIRED)

# The fuzz build is its own build tree: the scene library instrumented for libFuzzer and the fuzz
# target, nothing else (ctest -L fuzz).
if(PBDWOOD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PBDWOOD_FUZZ=ON needs Clang for libFuzzer (got ${CMAKE_CXX_COMPILER_ID}): "
                        "configure with -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_subdirectory(wood)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(wood)
add_subdirectory(pbdwood)
if(PBDWOOD_BUILD_FEM)
  add_subdirectory(fem_reference)
endif()

if(PBDWOOD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(PBDWOOD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# benchmarks/ also holds the FE driver that the default suite's fem.bench_smoke runs.
if(PBDWOOD_BUILD_BENCHMARKS OR (PBDWOOD_BUILD_FEM AND PBDWOOD_BUILD_TESTS))
  add_subdirectory(benchmarks)
endif()

# find_package(pbdwood) for downstream users: pbdwood::wood, pbdwood::core, pbdwood::io and, when
# built, pbdwood::fem (cmake/pbdwoodConfig.cmake.in).
include(CMakePackageConfigHelpers)
install(EXPORT pbdwoodTargets NAMESPACE pbdwood:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pbdwood)
configure_package_config_file(cmake/pbdwoodConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/pbdwoodConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pbdwood)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pbdwoodConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pbdwoodConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/pbdwoodConfigVersion.cmake
  cmake/FindCHOLMOD.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pbdwood)
