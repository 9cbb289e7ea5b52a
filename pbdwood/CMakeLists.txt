# pbdwood: the PBD solver (core, no I/O dependencies), its writers (VTK XML, HDF5, JSON) and the
# command-line program. The core links only Eigen, OpenMP and the shared wood component, so the
# viewer and benchmarks can use it without HDF5.
add_library(pbdwood_core)
add_library(pbdwood::core ALIAS pbdwood_core)
set_target_properties(pbdwood_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_sources(pbdwood_core PRIVATE
  src/pbdwood/model/particles.cpp
  src/pbdwood/model/rods.cpp
  src/pbdwood/model/shape_matching_groups.cpp
  src/pbdwood/model/topology.cpp
  src/pbdwood/constraints/shape_matching.cpp
  src/pbdwood/constraints/shape_matching_batch.cpp
  src/pbdwood/constraints/cosserat.cpp
  src/pbdwood/constraints/rod_direct_solver.cpp
  src/pbdwood/prep/colouring.cpp
  src/pbdwood/prep/stiffness_mapping.cpp
  src/pbdwood/prep/lattice_builder.cpp
  src/pbdwood/prep/model_assembly.cpp
  src/pbdwood/prep/scene_handles.cpp
  src/pbdwood/solver/numerics.cpp
  src/pbdwood/solver/solver.cpp
  src/pbdwood/solver/constraint_forces.cpp
  src/pbdwood/solver/group_strain.cpp
  src/pbdwood/solver/fracture.cpp
  src/pbdwood/solver/fracture_cut.cpp
  src/pbdwood/solver/group_failure.cpp
  src/pbdwood/solver/skinning.cpp
  src/pbdwood/solver/crack_surface.cpp
  src/pbdwood/global/dofs.cpp
  src/pbdwood/global/elastic_terms.cpp
  src/pbdwood/global/coarse_space.cpp
  src/pbdwood/global/preconditioner.cpp
  src/pbdwood/global/global_solver.cpp)
# The SIMD kernels (constraints/lanes.hpp) take lane-wise square roots; with errno semantics GCC
# keeps each one scalar with a libm fallback (nothing in the kernels reads errno). -Wno-psabi:
# the baseline clone is told that 32-byte vectors would be passed differently with AVX, but the
# lane helpers are all inlined, so no vector crosses a call (the note is about calls only).
set_source_files_properties(
  src/pbdwood/constraints/shape_matching.cpp
  src/pbdwood/constraints/shape_matching_batch.cpp
  src/pbdwood/constraints/cosserat.cpp
  src/pbdwood/constraints/rod_direct_solver.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-Wno-psabi")
target_include_directories(pbdwood_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# CHOLMOD factors the global solver's coarse Galerkin matrix (global/coarse_space.cpp).
find_package(CHOLMOD REQUIRED)
target_compile_features(pbdwood_core PUBLIC cxx_std_20)
target_link_libraries(pbdwood_core PUBLIC pbdwood::wood Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CHOLMOD::CHOLMOD $<BUILD_INTERFACE:pbdwood_warnings> $<BUILD_INTERFACE:pbdwood_optimise>)

# Mesh preprocessing: closed surfaces read and checked (CGAL's Polygon Mesh Processing, gmsh's
# API for .msh), filled with particles and rods (voro++ for the Voronoi cells). A separate library
# so that the core stays free of CGAL, GMP, gmsh and voro++.
find_package(CGAL CONFIG REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY voro++ REQUIRED)
add_library(pbdwood_mesh STATIC
  src/pbdwood/mesh/cell_clipping.cpp
  src/pbdwood/mesh/cgal_mesh.cpp
  src/pbdwood/mesh/convex_patch.cpp
  src/pbdwood/mesh/fibre_sampling.cpp
  src/pbdwood/mesh/gmsh_surface.cpp
  src/pbdwood/mesh/patch_clipping.cpp
  src/pbdwood/mesh/sampled_model.cpp
  src/pbdwood/mesh/surface_mesh.cpp
  src/pbdwood/mesh/voronoi_cells.cpp
  src/pbdwood/mesh/voronoi_fracture_mesh.cpp)
add_library(pbdwood::mesh ALIAS pbdwood_mesh)
set_target_properties(pbdwood_mesh PROPERTIES EXPORT_NAME mesh POSITION_INDEPENDENT_CODE ON)
target_include_directories(pbdwood_mesh PRIVATE ${GMSH_INCLUDE_DIR} ${VORO_INCLUDE_DIR})
target_link_libraries(pbdwood_mesh PUBLIC pbdwood::core
  PRIVATE pbdwood::skeleton_solid CGAL::CGAL ${GMSH_LIBRARY} ${VORO_LIBRARY} $<BUILD_INTERFACE:pbdwood_warnings>
  $<BUILD_INTERFACE:pbdwood_optimise>)

# Writers. The serial HDF5 lives here and never meets deal.II (which uses the MPI HDF5). The VTK
# XML files (.vtp, .pvd) are written directly (io/vtk_writer.hpp), so nothing links VTK, whose
# Debian package cannot be installed beside ParaView's Python.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(pbdwood_io)
add_library(pbdwood::io ALIAS pbdwood_io)
set_target_properties(pbdwood_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
target_sources(pbdwood_io PRIVATE
  src/pbdwood/io/vtk_writer.cpp
  src/pbdwood/io/vtu_writer.cpp
  src/pbdwood/io/hdf5_series.cpp
  src/pbdwood/io/prep.cpp
  src/pbdwood/io/run.cpp)
# Installed, the static library names the HDF5 libraries by path: FindHDF5 (which would give
# HDF5::HDF5) needs the C language enabled, which a C++ consumer should not have to do.
set(pbdwood_io_installed_hdf5)
foreach(lib IN LISTS HDF5_C_LIBRARIES)
  list(APPEND pbdwood_io_installed_hdf5 $<INSTALL_INTERFACE:${lib}>)
endforeach()
target_link_libraries(pbdwood_io PUBLIC pbdwood::core pbdwood::mesh
  PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:HDF5::HDF5> ${pbdwood_io_installed_hdf5}
  $<BUILD_INTERFACE:pbdwood_warnings> $<BUILD_INTERFACE:pbdwood_optimise>)

# The program: one subcommand per file in app/, command line parsed by CLI11 (header-only).
find_package(CLI11 CONFIG REQUIRED)
add_executable(pbdwood app/main.cpp app/prep_command.cpp app/run_command.cpp)
target_link_libraries(pbdwood PRIVATE pbdwood::io CLI11::CLI11 pbdwood_warnings pbdwood_optimise)

install(TARGETS pbdwood_core pbdwood_mesh pbdwood_io EXPORT pbdwoodTargets)
install(TARGETS pbdwood RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/pbdwood DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
