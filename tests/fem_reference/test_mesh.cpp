// gmsh volume meshes (tests/fem_reference/meshes/*.geo, meshed at build time) with supports and
// loads from gmsh physical groups.
//  - The cantilever as a gmsh mesh, read through a scene file (geometry.type "mesh", regions by
//    physical group), gives the box scene's answer on the same cells to solver tolerance, and
//    Timoshenko's within 1 %.
//  - Rotation invariance at an arbitrary angle: the same beam meshed rotated by 0.7 rad about
//    (1, 2, 3), with grain, load and gravity rotated alike, gives the rotated response.
//  - Bad physical-group names are refused naming the file and key; so are a mesh that mixes
//    hexahedra and tetrahedra, and the matrix-free solver on tetrahedra.
//  - A tetrahedral mesh damages and writes the run's files (ParaView series, curves.h5,
//    summary.json) as a hexahedral one does.
//  - A tetrahedral mesh with physical-group supports gives the same answer on 2 ranks as on 1
//    (GmshMeshMpi.*, run under mpirun -np 2 by fem.mesh_mpi).
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/run_output.hpp"
#include "fem_test_scenes.hpp"
#include "fem_test_solve.hpp"

using namespace fem_reference;
using fem_test::box;
namespace fs = std::filesystem;

namespace {

const fs::path k_mesh_dir = PBDWOOD_FEM_MESH_DIR;

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

/// A scene file next to the mesh (so the relative path is resolved as for users), read back.
wood::Scene mesh_scene_file(const std::string& name, const std::string& msh,
                            const nlohmann::json& fibers, const Eigen::Vector3d& tip_force,
                            const Eigen::Vector3d& gravity) {
  const nlohmann::json j = {
      {"name", name},
      {"geometry", {{"type", "mesh"}, {"file", msh}}},
      {"fibers", fibers},
      {"material", {{"preset", "sitka-spruce"}}},
      {"supports", {{{"name", "root"}, {"type", "clamp"}, {"physical_group", "root"}}}},
      {"loads",
       {{{"name", "tip"},
         {"type", "force"},
         {"physical_group", "tip"},
         {"value", {tip_force[0], tip_force[1], tip_force[2]}}}}},
      {"gravity", {gravity[0], gravity[1], gravity[2]}},
      {"end_time_s", 1.0},
      {"fem", {{"degree", 2}, {"load_steps", 1}}}};
  const fs::path file = k_mesh_dir / (name + ".json");
  if (root()) std::ofstream(file) << j.dump(2);
  MPI_Barrier(MPI_COMM_WORLD);
  return wood::load_scene(file);
}

nlohmann::json uniform_fibers(const Eigen::Vector3d& L, const Eigen::Vector3d& R) {
  return {{"type", "uniform"}, {"L", {L[0], L[1], L[2]}}, {"R", {R[0], R[1], R[2]}}};
}

using fem_test::Response;

Response solve(const wood::Scene& scene, ProblemSettings s) {
  return fem_test::elastic_response(scene, s);
}

Eigen::Matrix3d to_matrix(const dealii::SymmetricTensor<2, 3>& t) {
  Eigen::Matrix3d m;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j) m(i, j) = t[i][j];
  return m;
}

}  // namespace

// Mesh 40 x 4 x 4 Q2 both ways. A force on a physical *surface* is a uniform traction F / A
// (the box scene gets the same through the surface_loads hook), and the tip displacement is the
// area mean over the face in both. The meshes have the same vertices up to rounding, so the two
// answers agree to solver tolerance (CG to 1e-12 relative residual; measured 2e-12, bound 1e-8);
// Timoshenko within 1 % as for the box (test_cantilever.cpp; measured -0.16 %).
TEST(GmshMesh, CantileverFromPhysicalGroupsMatchesTheBoxMesh) {
  const Eigen::Vector3d F(0, 0, -50);
  const wood::Scene mesh = mesh_scene_file("cantilever_n4", "cantilever_n4.msh",
                                           uniform_fibers({1, 0, 0}, {0, 1, 0}), F, {0, 0, 0});
  ASSERT_EQ(mesh.geometry.type, wood::Geometry::Type::mesh);
  ProblemSettings from_scene = settings_from_scene(mesh);
  const Response rm = solve(mesh, from_scene);
  EXPECT_EQ(rm.run.cells, 40u * 4u * 4u);

  wood::Scene boxed = fem_test::cantilever();
  boxed.material = mesh.material;
  ProblemSettings s;
  s.cells = {{40, 4, 4}};
  s.load_steps = 1;
  VerificationHooks hooks;
  hooks.surface_loads = {"tip"};
  const Response rb = fem_test::elastic_response(boxed, s, hooks);

  const Eigen::Vector3d um = rm.run.handle("tip").displacement_m.back();
  const Eigen::Vector3d ub = rb.run.handle("tip").displacement_m.back();
  const Eigen::Vector3d fm = rm.run.handle("root").reaction_force_N.back();
  const Eigen::Vector3d fb = rb.run.handle("root").reaction_force_N.back();
  EXPECT_LT((um - ub).norm(), 1e-8 * ub.norm());
  EXPECT_LT((fm - fb).norm(), 1e-8 * fb.norm());
  EXPECT_LT((fm + F).norm(), 1e-6 * F.norm());  // the root holds the load
  const double timoshenko = fem_test::timoshenko_tip_deflection(boxed, 50.0);
  EXPECT_LT(std::abs(-um[2] / timoshenko - 1), 0.01);
  if (root())
    std::cout << "  gmsh 40x4x4: tip " << -um[2] << " m, box mesh " << -ub[2]
              << " m (relative difference " << (um - ub).norm() / ub.norm() << "), Timoshenko "
              << timoshenko << " m (" << 100 * (-um[2] / timoshenko - 1) << " %)\n";
}

// Arbitrary-angle rotation: Q = rotation by 0.7 rad about (1, 2, 3) (cantilever.geo builds the
// rotated mesh with the same Rodrigues formula). Grain and load oblique to the beam, gravity on.
// Mesh 20 x 2 x 2 Q2. The rotated mesh's vertices are Q x to rounding (~1e-16), so the responses
// agree to solver tolerance (measured 2.2e-11 relative, bound 1e-8); a grain left unrotated
// changes them by order one.
TEST(GmshMesh, ArbitraryRotationRotatesTheResponse) {
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d L(1, 0.2, 0.1), R(-0.2, 1, 0.3), F(10, 20, -50), g(0, 0, -9.81);
  const Eigen::Vector3d Rp = R - R.dot(L.normalized()) * L.normalized();  // exactly normal to L
  const wood::Scene a =
      mesh_scene_file("cantilever_n2", "cantilever_n2.msh", uniform_fibers(L, Rp), F, g);
  const wood::Scene b = mesh_scene_file("cantilever_n2_rotated", "cantilever_n2_rotated.msh",
                                        uniform_fibers(Q * L, Q * Rp), Q * F, Q * g);
  const Response ra = solve(a, settings_from_scene(a));
  const Response rb = solve(b, settings_from_scene(b));
  double worst = 0;
  const Eigen::Vector3d ua = Q * ra.run.handle("tip").displacement_m.back();
  const Eigen::Vector3d ub = rb.run.handle("tip").displacement_m.back();
  EXPECT_LT((ua - ub).norm(), 1e-8 * ua.norm());
  worst = std::max(worst, (ua - ub).norm() / ua.norm());
  const Eigen::Vector3d fa = Q * ra.run.handle("root").reaction_force_N.back();
  const Eigen::Vector3d fb = rb.run.handle("root").reaction_force_N.back();
  EXPECT_LT((fa - fb).norm(), 1e-8 * fa.norm());
  worst = std::max(worst, (fa - fb).norm() / fa.norm());
  const Eigen::Matrix3d sa = Q * to_matrix(ra.stats.mean_stress) * Q.transpose();
  const Eigen::Matrix3d sb = to_matrix(rb.stats.mean_stress);
  EXPECT_LT((sa - sb).norm(), 1e-8 * sa.norm());
  worst = std::max(worst, (sa - sb).norm() / sa.norm());
  // The rotated beam with the grain *not* rotated is a different problem.
  const wood::Scene c =
      mesh_scene_file("cantilever_n2_rotated_grain_fixed", "cantilever_n2_rotated.msh",
                      uniform_fibers(L, Rp), Q * F, Q * g);
  const Response rc = solve(c, settings_from_scene(c));
  EXPECT_GT((ua - rc.run.handle("tip").displacement_m.back()).norm(), 1e-2 * ua.norm());
  if (root())
    std::cout << "  rotation by 0.7 rad about (1,2,3): largest relative difference " << worst
              << "\n";
}

TEST(GmshMesh, UnknownPhysicalGroupIsRefusedNamingFileAndKey) {
  wood::Scene s = mesh_scene_file("cantilever_n2_bad_group", "cantilever_n2.msh",
                                  uniform_fibers({1, 0, 0}, {0, 1, 0}), {0, 0, -1}, {0, 0, 0});
  s.loads[0].physical_group = "tpi";
  try {
    OrthotropicProblem<3> problem(s, settings_from_scene(s), MPI_COMM_WORLD);
    problem.run();
    FAIL() << "accepted an unknown physical group";
  } catch (const wood::SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(s.file.string() + ": loads[0].physical_group: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("tpi"), std::string::npos) << msg;
    EXPECT_NE(msg.find("root, tip"), std::string::npos) << "lists the known groups: " << msg;
  }
  // The resolution of a mesh geometry is the file's.
  s.fem->cells_per_m = 100;
  EXPECT_THROW(settings_from_scene(s), wood::SceneError);
}

// A mesh of hexahedra and tetrahedra together (meshes/mixed_hex_tet.geo) is bad input: one
// SceneError naming the scene file and geometry.file, before anything is solved.
TEST(GmshMesh, MixedHexahedraAndTetrahedraAreRefusedNamingFileAndField) {
  const wood::Scene s =
      mesh_scene_file("mixed_hex_tet", "mixed_hex_tet.msh", uniform_fibers({1, 0, 0}, {0, 1, 0}),
                      {0, 0, -1}, {0, 0, 0});
  try {
    OrthotropicProblem<3> problem(s, settings_from_scene(s), MPI_COMM_WORLD);
    problem.run();
    FAIL() << "accepted a mesh of mixed cell kinds";
  } catch (const wood::SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(s.file.string() + ": geometry.file: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("mixed_hex_tet.msh mixes cell kinds"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Hex"), std::string::npos) << "names the kinds found: " << msg;
    EXPECT_NE(msg.find("Tet"), std::string::npos) << "names the kinds found: " << msg;
  }
}

// The matrix-free back-end is built on hexahedra (sum factorisation): a tetrahedral mesh with
// fem.linear_solver "matrix_free" is refused naming that setting.
TEST(GmshMesh, MatrixFreeSolverRefusesTetrahedraNamingTheSetting) {
  const wood::Scene s =
      mesh_scene_file("cantilever_tet_n2_matrix_free", "cantilever_tet_n2.msh",
                      uniform_fibers({1, 0, 0}, {0, 1, 0}), {0, 0, -50}, {0, 0, 0});
  ProblemSettings settings = settings_from_scene(s);
  settings.linear.method = "matrix_free";
  settings.damage = false;
  try {
    OrthotropicProblem<3> problem(s, settings, MPI_COMM_WORLD);
    problem.run();
    FAIL() << "matrix-free solve accepted a tetrahedral mesh";
  } catch (const wood::SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(s.file.string() + ": fem.linear_solver: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("tetrahedral"), std::string::npos) << msg;
  }
}

// Run under mpirun -np 2: a tetrahedral mesh (meshes/cantilever_tet.geo, n = 2: 188 vertices,
// P2) clamped and loaded through its physical groups "root" and "tip", distributed over 2 ranks
// (METIS partition, parallel::fullydistributed::Triangulation) and solved on rank 0 alone, gives
// the same tip displacement and root reaction to solver tolerance (CG to 1e-12 relative
// residual; bound 1e-8, as for the hexahedral meshes), and the root holds the load.
TEST(GmshMeshMpi, TetrahedralMeshOnTwoRanksMatchesOneRank) {
  const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  ASSERT_GE(ranks, 2u) << "run this test under mpirun -np 2";
  const Eigen::Vector3d F(0, 0, -50);
  const wood::Scene s = mesh_scene_file("cantilever_tet_n2", "cantilever_tet_n2.msh",
                                        uniform_fibers({1, 0, 0}, {0, 1, 0}), F, {0, 0, 0});
  const auto tip_and_root = [&](MPI_Comm comm) {
    ProblemSettings settings = settings_from_scene(s);
    settings.damage = false;
    settings.linear.relative_tolerance = 1e-12;
    OrthotropicProblem<3> problem(s, settings, comm);
    const RunResult r = problem.run();
    Eigen::Matrix<double, 6, 1> out;
    out << r.handle("tip").displacement_m.back(), r.handle("root").reaction_force_N.back();
    return out;
  };
  const Eigen::Matrix<double, 6, 1> distributed = tip_and_root(MPI_COMM_WORLD);
  Eigen::Matrix<double, 6, 1> serial = Eigen::Matrix<double, 6, 1>::Zero();
  if (root()) serial = tip_and_root(MPI_COMM_SELF);
  MPI_Bcast(serial.data(), 6, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  const Eigen::Vector3d u_d = distributed.head<3>(), u_s = serial.head<3>();
  const Eigen::Vector3d f_d = distributed.tail<3>(), f_s = serial.tail<3>();
  EXPECT_LT((u_d - u_s).norm(), 1e-8 * u_s.norm());
  EXPECT_LT((f_d - f_s).norm(), 1e-8 * f_s.norm());
  EXPECT_LT((f_d + F).norm(), 1e-6 * F.norm());
  EXPECT_GT(-u_s[2], 0.0);
  if (root())
    std::cout << "  tetrahedra, tip z: " << ranks << " ranks " << u_d[2] << " m, 1 rank " << u_s[2]
              << " m, relative difference " << (u_d - u_s).norm() / u_s.norm() << '\n';
}

// The damage model and the files of a run on tetrahedra: the sitka-spruce cantilever of
// cantilever_tet.geo (n = 2, 422 cells, P2) clamped at its "root" group and bent by a prescribed
// tip displacement (physical group "tip") of 5 mm, then 10 mm. The first step is elastic; in the
// second the outer fibres pass the tensile strength (measured: fibre-tension damage 0.34, 1.7 J
// dissipated, reaction 2515 -> 4754 N), so the reaction falls below twice the first step's, energy
// is dissipated, and the ParaView series (quadratic tetrahedra, one record per step), curves.h5
// and summary.json are written.
TEST(GmshMesh, TetrahedralMeshDamagesAndWritesTheRunsFiles) {
  const nlohmann::json j = {
      {"name", "cantilever_tet_n2_damage"},
      {"geometry", {{"type", "mesh"}, {"file", "cantilever_tet_n2.msh"}}},
      {"fibers", uniform_fibers({1, 0, 0}, {0, 1, 0})},
      {"material", {{"preset", "sitka-spruce"}}},
      {"supports", {{{"name", "root"}, {"type", "clamp"}, {"physical_group", "root"}}}},
      {"loads",
       {{{"name", "tip"},
         {"type", "displacement"},
         {"physical_group", "tip"},
         {"value", {0, 0, -0.01}},
         {"ramp_s", 1.0}}}},
      {"gravity", {0, 0, 0}},
      {"end_time_s", 1.0},
      {"fem", {{"degree", 2}, {"load_steps", 2}}}};
  const fs::path file = k_mesh_dir / "cantilever_tet_n2_damage.json";
  const fs::path out = k_mesh_dir / "cantilever_tet_n2_damage_out";
  if (root()) std::ofstream(file) << j.dump(2);
  MPI_Barrier(MPI_COMM_WORLD);
  const wood::Scene s = wood::load_scene(file);
  const RunResult r = run_to_directory(s, settings_from_scene(s), out, MPI_COMM_WORLD);
  ASSERT_FALSE(r.stopped) << r.stop_message;
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_EQ(r.cells, 422u);
  EXPECT_TRUE(r.damage);
  EXPECT_EQ(r.steps[1].max_damage, 0.0);
  EXPECT_GT(r.steps[2].max_mode_damage[0], 0.1);
  EXPECT_GT(r.steps[2].dissipated_energy_J, 0.1);
  const std::vector<Eigen::Vector3d>& F = r.handle("tip").reaction_force_N;
  EXPECT_LT(std::abs(F[2][2]), 2 * std::abs(F[1][2]) * 0.99);
  for (const char* f : {"series.pvd", "curves.h5", "summary.json", "solution_0002.pvtu"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  if (root()) {
    std::ifstream vtu(out / "solution_0002.0.vtu");
    const std::string text((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
    // Degree 2: each tetrahedron is written as one quadratic tetrahedron of 10 points.
    EXPECT_NE(text.find("NumberOfPoints=\"4220\" NumberOfCells=\"422\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"d_ft\""), std::string::npos);
    std::cout << "  tetrahedra, damage: max d_ft " << r.steps[2].max_mode_damage[0]
              << ", dissipated " << r.steps[2].dissipated_energy_J << " J, tip reaction " << F[1][2]
              << " -> " << F[2][2] << " N\n";
  }
}
