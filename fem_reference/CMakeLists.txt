# The deal.II FE reference. deal.II's flags are confined to the targets made here: the library
# pbdwood_fem (pbdwood::fem) and the executable fem_reference. Nothing on the PBD side links them.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/pbdwood_fem_deal_ii.cmake)

add_library(pbdwood_fem)
add_library(pbdwood::fem ALIAS pbdwood_fem)
set_target_properties(pbdwood_fem PROPERTIES EXPORT_NAME fem)
target_sources(pbdwood_fem PRIVATE
  src/fem_reference/voigt.cpp
  src/fem_reference/constitutive.cpp
  src/fem_reference/amg_cg_solver.cpp
  src/fem_reference/rigid_body_modes.cpp
  src/fem_reference/elasticity_operator.cpp
  src/fem_reference/matrix_free_solver.cpp
  src/fem_reference/problem_settings.cpp
  src/fem_reference/run_result.cpp
  src/fem_reference/mesh_from_scene.cpp
  src/fem_reference/skeleton_mesh.cpp
  src/fem_reference/handles.cpp
  src/fem_reference/scene_checks.cpp
  src/fem_reference/linear_backend.cpp
  src/fem_reference/assembled_backend.cpp
  src/fem_reference/matrix_free_backend.cpp
  src/fem_reference/cell_assembly.cpp
  src/fem_reference/energy_balance.cpp
  src/fem_reference/load_step_control.cpp
  src/fem_reference/newton_iteration.cpp
  src/fem_reference/paraview_series.cpp
  src/fem_reference/orthotropic_problem.cpp
  src/fem_reference/run_output.cpp)
set_target_properties(pbdwood_fem PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(pbdwood_fem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
pbdwood_fem_setup_target(pbdwood_fem)
# The plain signature throughout (see cmake/pbdwood_fem_deal_ii.cmake), which makes every library
# it names part of the interface. The project's warning and optimisation flags are the build's
# own, so they go into LINK_LIBRARIES alone (what the target itself is built with), not into
# INTERFACE_LINK_LIBRARIES, which the installed package would pass on.
target_link_libraries(pbdwood_fem pbdwood::wood pbdwood::skeleton_solid nlohmann_json::nlohmann_json)
set_property(TARGET pbdwood_fem APPEND PROPERTY LINK_LIBRARIES pbdwood_warnings pbdwood_optimise)

# The program; its command line is parsed by CLI11 (header-only).
find_package(CLI11 CONFIG REQUIRED)
add_executable(fem_reference app/main.cpp)
pbdwood_fem_setup_target(fem_reference)
target_link_libraries(fem_reference pbdwood::fem CLI11::CLI11 pbdwood_warnings pbdwood_optimise)

install(TARGETS pbdwood_fem EXPORT pbdwoodTargets)
install(TARGETS fem_reference RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/fem_reference DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
