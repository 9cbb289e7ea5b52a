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
  src/wood/crack_band.cpp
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

# The skeleton's solid through gmsh's OpenCASCADE kernel, for both methods: pbdwood meshes its
# surface, fem_reference its volume. gmsh brings no HDF5, so it may sit in either process.
# Not in the fuzz build, which fuzzes the scene reader alone (and has no OpenMP).
if(NOT PBDWOOD_FUZZ)
  find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
  find_library(GMSH_LIBRARY gmsh REQUIRED)
  add_library(pbdwood_skeleton_solid STATIC src/wood/skeleton_solid.cpp)
  add_library(pbdwood::skeleton_solid ALIAS pbdwood_skeleton_solid)
  set_target_properties(pbdwood_skeleton_solid PROPERTIES EXPORT_NAME skeleton_solid
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(pbdwood_skeleton_solid PRIVATE ${GMSH_INCLUDE_DIR})
  target_link_libraries(pbdwood_skeleton_solid PUBLIC pbdwood::wood
    PRIVATE ${GMSH_LIBRARY} OpenMP::OpenMP_CXX $<BUILD_INTERFACE:pbdwood_warnings>
    $<BUILD_INTERFACE:pbdwood_optimise>)
  install(TARGETS pbdwood_skeleton_solid EXPORT pbdwoodTargets)
endif()
