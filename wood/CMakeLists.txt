# The shared scene and material component: read by pbdwood and fem_reference alike.
# Depends on Eigen and nlohmann-json (both public: material_json.hpp returns a json) and, privately, the
# header-only nanoflann, so it can live in either process.
add_library(pbdwood_wood)
add_library(pbdwood::wood ALIAS pbdwood_wood)
set_target_properties(pbdwood_wood PROPERTIES EXPORT_NAME wood POSITION_INDEPENDENT_CODE ON)
target_sources(pbdwood_wood PRIVATE
  src/wood/material.cpp
  src/wood/material_json.cpp
  src/wood/species_presets.cpp
  src/wood/scene_json.cpp
  src/wood/skeleton.cpp
  src/wood/fibre_file.cpp
  src/wood/fibre_samples.cpp
  src/wood/failure_criterion.cpp
  src/wood/staged_directory.cpp)
target_include_directories(pbdwood_wood PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# C++20 is a usage requirement (the headers use it); warnings, optimisation and sanitizer flags are
# the build's own and stay out of the installed interface.
target_compile_features(pbdwood_wood PUBLIC cxx_std_20)
target_link_libraries(pbdwood_wood PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:pbdwood_warnings> $<BUILD_INTERFACE:nanoflann::nanoflann>
  $<BUILD_INTERFACE:pbdwood_optimise>)
install(TARGETS pbdwood_wood EXPORT pbdwoodTargets)
install(DIRECTORY src/wood DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
