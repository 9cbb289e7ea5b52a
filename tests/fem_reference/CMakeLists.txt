# Tests of the deal.II FE reference. Labels: fem on all; unit (fast checks), physics
# (verification against analytic answers), mpi (2 ranks), sweep (refinement studies, slow, not in
# the default run: `ctest -L sweep`).
include(${CMAKE_CURRENT_SOURCE_DIR}/../../fem_reference/cmake/pbdwood_fem_deal_ii.cmake)
set(PBDWOOD_FEM_MPIEXEC mpirun --allow-run-as-root --oversubscribe -np 2)

add_library(pbdwood_fem_gtest_main OBJECT mpi_gtest_main.cpp)
pbdwood_fem_setup_target(pbdwood_fem_gtest_main)
target_link_libraries(pbdwood_fem_gtest_main GTest::gtest pbdwood_optimise)

function(pbdwood_fem_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:pbdwood_fem_gtest_main>)
  pbdwood_fem_setup_target(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} pbdwood::fem GTest::gtest pbdwood_warnings pbdwood_optimise)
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
# The test runs some command lines on 2 ranks itself: the launcher as one shell word sequence.
string(JOIN " " pbdwood_fem_mpiexec_line ${PBDWOOD_FEM_MPIEXEC})
target_link_libraries(fem_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json pbdwood::wood pbdwood_warnings
  pbdwood_optimise)
target_compile_features(fem_cli_tests PRIVATE cxx_std_20)
target_compile_definitions(fem_cli_tests PRIVATE
  PBDWOOD_FEM_REFERENCE_EXE="$<TARGET_FILE:fem_reference>"
  PBDWOOD_FEM_MPIEXEC="${pbdwood_fem_mpiexec_line}"
  PBDWOOD_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
add_dependencies(fem_cli_tests fem_reference)
add_test(NAME fem.cli COMMAND fem_cli_tests)
# TIMEOUT: the two overloaded runs (Cli.ALoadPathThatCannotBeCompleted*) cut their first step back
# to 1/1024 of it without converging; measured 96 s on 1 rank and 267 s on 2 ranks, the whole
# binary ~410 s, on a machine shared with other jobs.
set_tests_properties(fem.cli PROPERTIES LABELS "fem;unit;mpi" TIMEOUT 900)
# The example scene distributed over 2 ranks through the command line.
add_test(NAME fem.cli_mpi
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_reference> run
          ${CMAKE_CURRENT_SOURCE_DIR}/../../scenes/spruce-cantilever.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_mpi_out)
set_tests_properties(fem.cli_mpi PROPERTIES LABELS "fem;mpi" TIMEOUT 120)

# Smoke run of the benchmark driver (benchmarks/bench_fem_reference.cpp, built with the tests even
# without PBDWOOD_BUILD_BENCHMARKS): the example scene file as written (preset material from the
# JSON), 50 x 5 x 5 Q2 on 2 ranks, against Timoshenko at the effective lever arm within 1 % (the
# converged 3D answer is 0.17 % stiffer: the clamp end effect).
add_test(NAME fem.bench_smoke COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:bench_fem_reference>
         --cells 50 5 5 --check-timoshenko 0.01)
set_tests_properties(fem.bench_smoke PROPERTIES LABELS "fem;physics;mpi" TIMEOUT 120)

# Continuum damage: one-element laws and dissipation.
pbdwood_fem_test(fem_damage_tests test_damage.cpp)
add_test(NAME fem.damage COMMAND fem_damage_tests --gtest_filter=Damage.*:LoadSteps.*)
set_tests_properties(fem.damage PROPERTIES LABELS "fem;physics" TIMEOUT 120)

# Compression plasticity: one-element laws along L, R, T, load-unload, the consistent tangent.
pbdwood_fem_test(fem_compression_tests test_compression.cpp)
add_test(NAME fem.compression COMMAND fem_compression_tests --gtest_filter=Compression.*)
set_tests_properties(fem.compression PROPERTIES LABELS "fem;physics" TIMEOUT 120)

# Saint-Venant torsion of the orthotropic rectangular bar (spruce preset) against the series.
pbdwood_fem_test(fem_torsion_tests test_torsion.cpp)
add_test(NAME fem.torsion COMMAND fem_torsion_tests --gtest_filter=Torsion.*)
set_tests_properties(fem.torsion PROPERTIES LABELS "fem;physics" TIMEOUT 300)
add_test(NAME fem.torsion_sweep
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_torsion_tests> --gtest_filter=TorsionSweep.*)
set_tests_properties(fem.torsion_sweep PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 1800)

# Rotation invariance: geometry, supports, loads and grain rotated together.
pbdwood_fem_test(fem_rotation_tests test_rotation.cpp)
add_test(NAME fem.rotation COMMAND fem_rotation_tests)
set_tests_properties(fem.rotation PROPERTIES LABELS "fem;physics" TIMEOUT 120)

# gmsh volume meshes (hexahedra and tetrahedra), generated at build time from the committed .geo
# files.
find_program(PBDWOOD_GMSH gmsh REQUIRED)
set(PBDWOOD_FEM_MESH_DIR ${CMAKE_CURRENT_BINARY_DIR}/meshes)
set(pbdwood_fem_meshes)
# pbdwood_gmsh_mesh(OUT GEO [-setnumber NAME VALUE]...)
# Verbosity 1 (errors only): for the finer quarter rings gmsh 4.8 warns that it cannot invert the
# parametrisation of the cylindrical faces for some extruded nodes ("xyz error 5e-5"); that only
# concerns the nodes' parametric coordinates, which the MSH file does not store. The node
# positions come from the extrusion itself and lie on their radii to 7e-14 m (checked on n = 4).
function(pbdwood_gmsh_mesh out geo)
  set(msh ${PBDWOOD_FEM_MESH_DIR}/${out})
  add_custom_command(OUTPUT ${msh}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PBDWOOD_FEM_MESH_DIR}
    COMMAND ${PBDWOOD_GMSH} -3 -v 1 ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/meshes/${geo} -o ${msh}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/meshes/${geo}
    COMMENT "gmsh ${geo} -> ${out}" VERBATIM)
  set(pbdwood_fem_meshes ${pbdwood_fem_meshes} ${msh} PARENT_SCOPE)
endfunction()
pbdwood_gmsh_mesh(cantilever_n2.msh cantilever.geo -setnumber n 2)
pbdwood_gmsh_mesh(cantilever_n4.msh cantilever.geo -setnumber n 4)
# Rotated by 0.7 rad about (1, 2, 3): the arbitrary-angle rotation-invariance case.
pbdwood_gmsh_mesh(cantilever_n2_rotated.msh cantilever.geo -setnumber n 2 -setnumber angle 0.7
                  -setnumber ax 1 -setnumber ay 2 -setnumber az 3)
foreach(n 1 2 4 8)
  pbdwood_gmsh_mesh(quarter_ring_n${n}.msh quarter_ring.geo -setnumber n ${n})
endforeach()
# Linear tetrahedra of the cantilever: n = 4 for the Timoshenko check, n = 2 for the 2-rank run.
pbdwood_gmsh_mesh(cantilever_tet_n2.msh cantilever_tet.geo -setnumber n 2)
pbdwood_gmsh_mesh(cantilever_tet_n4.msh cantilever_tet.geo -setnumber n 4)
pbdwood_gmsh_mesh(mixed_hex_tet.msh mixed_hex_tet.geo)
add_custom_target(pbdwood_fem_test_meshes DEPENDS ${pbdwood_fem_meshes})
target_compile_definitions(fem_cantilever_tests PRIVATE
  PBDWOOD_FEM_MESH_DIR="${PBDWOOD_FEM_MESH_DIR}")
add_dependencies(fem_cantilever_tests pbdwood_fem_test_meshes)

pbdwood_fem_test(fem_mesh_tests test_mesh.cpp)
target_compile_definitions(fem_mesh_tests PRIVATE PBDWOOD_FEM_MESH_DIR="${PBDWOOD_FEM_MESH_DIR}")
add_dependencies(fem_mesh_tests pbdwood_fem_test_meshes)
add_test(NAME fem.mesh COMMAND fem_mesh_tests --gtest_filter=-*Sweep*:GmshMeshMpi.*)
set_tests_properties(fem.mesh PROPERTIES LABELS "fem;physics" TIMEOUT 300)
# A tetrahedral mesh with physical-group supports: 2 ranks against 1.
add_test(NAME fem.mesh_mpi
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_mesh_tests> --gtest_filter=GmshMeshMpi.*)
set_tests_properties(fem.mesh_mpi PROPERTIES LABELS "fem;mpi;physics" TIMEOUT 120)

pbdwood_fem_test(fem_curved_branch_tests test_curved_branch.cpp)
target_compile_definitions(fem_curved_branch_tests PRIVATE
  PBDWOOD_FEM_MESH_DIR="${PBDWOOD_FEM_MESH_DIR}")
add_dependencies(fem_curved_branch_tests pbdwood_fem_test_meshes)
add_test(NAME fem.curved_branch COMMAND fem_curved_branch_tests --gtest_filter=CurvedBranch.*)
set_tests_properties(fem.curved_branch PROPERTIES LABELS "fem;physics" TIMEOUT 120)
add_test(NAME fem.curved_branch_mpi
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_curved_branch_tests> --gtest_filter=CurvedBranch.*)
set_tests_properties(fem.curved_branch_mpi PROPERTIES LABELS "fem;mpi;physics" TIMEOUT 300)
add_test(NAME fem.curved_branch_sweep
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_curved_branch_tests> --gtest_filter=CurvedBranchSweep.*)
set_tests_properties(fem.curved_branch_sweep PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 1800)
# Notched three-point bends: elastic rollers and cutout in the default suite (~5 s); the
# damage run of the G_f90 beam on its own (converged) mesh past the peak on 2 ranks (~1 min),
# label sweep; the study on that mesh and two refinements (~30 min) is
# fem.notched_beam_objectivity, also label sweep.
pbdwood_fem_test(fem_notched_beam_tests test_notched_beam.cpp)
target_compile_definitions(fem_notched_beam_tests PRIVATE
  PBDWOOD_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
add_test(NAME fem.notched_beam COMMAND fem_notched_beam_tests --gtest_filter=NotchedBeam.*)
set_tests_properties(fem.notched_beam PROPERTIES LABELS "fem;physics" TIMEOUT 60)
add_test(NAME fem.notched_beam_sweep
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_notched_beam_tests> --gtest_filter=NotchedBeamSweep.*)
set_tests_properties(fem.notched_beam_sweep PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 3600)
add_test(NAME fem.notched_beam_objectivity
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_notched_beam_tests>
          --gtest_filter=NotchedBeamObjectivity.*)
set_tests_properties(fem.notched_beam_objectivity PROPERTIES LABELS "fem;sweep;mpi" TIMEOUT 7200)

# Matrix-free solver (fem.linear_solver "matrix_free") against the assembled path, beam theory,
# and its refusal of damage runs; 1 and 2 ranks.
pbdwood_fem_test(fem_matrix_free_tests test_matrix_free.cpp)
add_test(NAME fem.matrix_free COMMAND fem_matrix_free_tests)
set_tests_properties(fem.matrix_free PROPERTIES LABELS "fem;physics" TIMEOUT 120)
add_test(NAME fem.matrix_free_mpi
  COMMAND ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_matrix_free_tests>)
set_tests_properties(fem.matrix_free_mpi PROPERTIES LABELS "fem;mpi;physics" TIMEOUT 120)

# The Wood Handbook's standard tests (label handbook, outside the default suite; issue-level
# acceptance: experiments/astm_d143.py --check): each scene runs on 2 ranks to past its peak, then
# its MOR, MOE and failure order are held to experiments/astm-d143-handbook.csv. The -fine scene
# is the Douglas-fir specimen on a finer mesh, whose peak must also be the coarse one's within 5 %
# (mesh objectivity). Debian's Python carries h5py (scripts/setup.sh).
set(PBDWOOD_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with h5py and numpy, for the handbook checks")
set(pbdwood_experiments ${CMAKE_CURRENT_SOURCE_DIR}/../../experiments)
foreach(specimen douglas-fir douglas-fir-fine sitka-spruce)
  string(REPLACE "-" "_" test_name "${specimen}")
  set(scene ${pbdwood_experiments}/astm-d143-bending-${specimen}.json)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/handbook/bending-${specimen})
  set(extra "")
  if(specimen STREQUAL "douglas-fir-fine")
    set(extra --same-peak-as ${CMAKE_CURRENT_BINARY_DIR}/handbook/bending-douglas-fir.json)
  endif()
  add_test(NAME fem.handbook.bending_${test_name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/handbook_test.sh ${out} ${PBDWOOD_PYTHON}
            ${pbdwood_experiments}/astm_d143.py ${pbdwood_experiments}/astm-d143-handbook.csv
            ${scene} ${extra} -- ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_reference>)
  # Measured 1.5 to 4.5 min on 2 ranks (docs/fem-verification.md); the issue allows 10 min.
  set_tests_properties(fem.handbook.bending_${test_name} PROPERTIES LABELS "fem;handbook;mpi"
    TIMEOUT 900 PROCESSORS 2)
endforeach()
# The uniaxial tests and the shear block: each returns the strength its material was given
# (f_c0, f_c90, f_t90 within 5 %; f_vLR within 15 %, a structural strength like the MOR), read off
# the curve by the standard's rule (experiments/astm_d143_strength.py, astm-d143-strength.csv).
foreach(test compression-parallel compression-perpendicular tension-perpendicular shear)
  foreach(species douglas-fir sitka-spruce)
    string(REPLACE "-" "_" test_name "${test}_${species}")
    set(scene ${pbdwood_experiments}/astm-d143-${test}-${species}.json)
    add_test(NAME fem.handbook.${test_name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/handbook_test.sh
              ${CMAKE_CURRENT_BINARY_DIR}/handbook/${test}-${species} ${PBDWOOD_PYTHON}
              ${pbdwood_experiments}/astm_d143_strength.py ${pbdwood_experiments}/astm-d143-strength.csv
              ${scene} -- ${PBDWOOD_FEM_MPIEXEC} $<TARGET_FILE:fem_reference>)
    # Measured 1.3 to 17 s on 2 ranks, the shear blocks 2.8 and 4.4 min.
    set_tests_properties(fem.handbook.${test_name} PROPERTIES LABELS "fem;handbook;mpi"
      TIMEOUT 900 PROCESSORS 2)
  endforeach()
endforeach()
set_tests_properties(fem.handbook.bending_douglas_fir PROPERTIES FIXTURES_SETUP handbook_douglas_fir)
set_tests_properties(fem.handbook.bending_douglas_fir_fine PROPERTIES
  FIXTURES_REQUIRED handbook_douglas_fir)

# Skeletons meshed with tetrahedra by fem_reference itself: the mesh's physical groups, the
# straight cylinder against Timoshenko (default suite) and its refinement (label sweep).
pbdwood_fem_test(fem_skeleton_tests test_skeleton.cpp)
target_compile_definitions(fem_skeleton_tests PRIVATE
  PBDWOOD_FEM_SKELETON_DIR="${CMAKE_CURRENT_BINARY_DIR}/skeleton_meshes")
add_test(NAME fem.skeleton COMMAND fem_skeleton_tests --gtest_filter=-*Sweep*)
set_tests_properties(fem.skeleton PROPERTIES LABELS "fem;physics" TIMEOUT 300)
add_test(NAME fem.skeleton_sweep COMMAND fem_skeleton_tests --gtest_filter=*Sweep*)
set_tests_properties(fem.skeleton_sweep PROPERTIES LABELS "fem;sweep" TIMEOUT 1800)
