// The example scene's cantilever (Q2) against Timoshenko beam theory.
//
// Cantilever.WithinOnePercentOfTimoshenko (default suite) asserts the tip deflection at the mesh
// stated below. CantileverSweep.* (label sweep) refines 2 -> 4 -> 8 (-> 16) cells through the
// depth, prints the error per mesh and the observed rate, and extrapolates (Richardson) to the
// converged FE answer, whose distance from Timoshenko is the end effect of clamping every DoF of
// the root face (warping and Poisson contraction suppressed there), not a discretisation error.
// Cantilever.TetrahedralMeshWithinOnePercentOfTimoshenko asserts the same on an unstructured
// tetrahedral gmsh mesh of the beam (P2 tetrahedra).
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <vector>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_test_scenes.hpp"

using namespace fem_reference;

namespace {

struct TipResult {
  double deflection;  // -u_z, area mean over the loaded end face [m]
  RunResult run;
};

TipResult solve(const wood::Scene& scene, unsigned int n_depth, MPI_Comm comm = MPI_COMM_WORLD) {
  ProblemSettings s;
  s.degree = 2;
  s.cells = {{10 * n_depth, n_depth, n_depth}};
  s.load_steps = 1;
  // fem_test::cantilever() loads its end face (a box thinner than a cell), which the scenes' body
  // force cannot do: beam theory's tip load needs the traction hook. The example scene uses the
  // shared body-force semantics.
  VerificationHooks hooks;
  if (scene.name == "cantilever") hooks.surface_loads = {"tip"};
  OrthotropicProblem<3> problem(scene, s, comm, hooks);
  TipResult r;
  r.run = problem.run();
  r.deflection = -r.run.handle("tip").displacement_m.back()[2];
  return r;
}

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

}  // namespace

// Stated mesh: 4 cells through the depth (40 x 4 x 4, Q2, 19 683 DoFs).
TEST(Cantilever, WithinOnePercentOfTimoshenko) {
  const wood::Scene scene = fem_test::cantilever();
  const double reference = fem_test::timoshenko_tip_deflection(scene, 50.0);
  const TipResult r = solve(scene, 4);
  const double error = r.deflection / reference - 1;
  if (root())
    std::cout << "  40x4x4 Q2: tip " << r.deflection << " m, Timoshenko " << reference
              << " m, error " << 100 * error << " %, " << r.run.linear_iterations
              << " CG iterations\n";
  EXPECT_LT(std::abs(error), 0.01);
}

// The same scene and reference on P2 tetrahedra (FE_SimplexP(2), QGaussSimplex(3)): the beam of
// meshes/cantilever_tet.geo with n = 4, unstructured linear tetrahedra of target edge 12.5 mm
// (4 through the depth, 1071 vertices, 3571 cells, 19 746 DoFs; 1.5 s alone on 1 core). Clamp and
// end-face traction are the box scene's (boxes at x = 0 and x = 0.5, the tip a uniform traction on
// the end face). Measured -0.173 %; n = 2, 3, 8 give -0.43, -0.19, -0.154 %, towards the
// hexahedra's converged -0.149 % (the clamp end effect).
TEST(Cantilever, TetrahedralMeshWithinOnePercentOfTimoshenko) {
  wood::Scene scene = fem_test::cantilever();
  scene.geometry.type = wood::Geometry::Type::mesh;
  scene.geometry.mesh_file = std::string(PBDWOOD_FEM_MESH_DIR) + "/cantilever_tet_n4.msh";
  const double reference = fem_test::timoshenko_tip_deflection(scene, 50.0);
  const TipResult r = solve(scene, 0);
  const double error = r.deflection / reference - 1;
  if (root())
    std::cout << "  tetrahedra (" << r.run.cells << " cells, " << r.run.dofs << " DoFs) P2: tip "
              << std::setprecision(8) << r.deflection << " m, Timoshenko " << reference
              << " m, error " << std::setprecision(4) << 100 * error << " %, "
              << r.run.linear_iterations << " CG iterations\n";
  EXPECT_LT(std::abs(error), 0.01);
}

TEST(CantileverSweep, ConvergesUnderRefinement) {
  const wood::Scene scene = fem_test::cantilever();
  const double reference = fem_test::timoshenko_tip_deflection(scene, 50.0);
  std::vector<unsigned int> meshes{2, 4, 8};
  if (const char* big = std::getenv("PBDWOOD_FEM_SWEEP_16"); big != nullptr && big[0] == '1')
    meshes.push_back(16);
  std::vector<double> d;
  if (root())
    std::cout << "  Timoshenko (kappa = 5/6): " << std::setprecision(8) << reference << " m\n"
              << "  n_depth  cells      DoFs   tip [m]       vs Timoshenko   CG its  wall [s]\n";
  for (const unsigned int n : meshes) {
    const TipResult r = solve(scene, n);
    d.push_back(r.deflection);
    if (root())
      std::cout << "  " << std::setw(7) << n << std::setw(7) << r.run.cells << std::setw(10)
                << r.run.dofs << "   " << std::setprecision(8) << r.deflection << "   "
                << std::showpos << std::setprecision(4) << 100 * (r.deflection / reference - 1)
                << std::noshowpos << " %   " << std::setw(6) << r.run.linear_iterations
                << std::setw(9) << std::setprecision(3) << r.run.wall_time_s << '\n';
  }
  const std::size_t k = d.size() - 1;
  const double rate =
      std::log(std::abs(d[k - 1] - d[k - 2]) / std::abs(d[k] - d[k - 1])) / std::log(2.0);
  const double extrapolated = d[k] + (d[k] - d[k - 1]) / (std::pow(2.0, rate) - 1);
  if (root())
    std::cout << "  observed rate of the tip deflection (last three meshes): " << rate
              << "\n  Richardson-extrapolated FE tip: " << std::setprecision(8) << extrapolated
              << " m = Timoshenko " << std::showpos << std::setprecision(4)
              << 100 * (extrapolated / reference - 1) << std::noshowpos
              << " % (clamp end effect + 3D shear distribution)\n";
  // Refinement makes the structure softer monotonically (the displacement-based FE solution is
  // a lower bound on compliance) and the differences shrink.
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_GT(d[i], d[i - 1]);
  EXPECT_GT(rate, 1.0);
  EXPECT_LT(std::abs(extrapolated / reference - 1), 0.01);
}

// The example scene's own regions with the shared load semantics: clamp = every node with
// x <= 0.01, load = body force over the material with x >= 0.49. Beam theory for that case is the
// cantilever clamped at c = 0.01 under a load spread over [0.49, 0.5], lever arm of its centre
// 0.495 - 0.01 = 0.485 m (fem_test::timoshenko_distributed_load_deflection). The clamp plane is
// the last node plane at or below x = 0.01, so the meshes below have a node plane there (Q2,
// h = 0.01 / k: nodes every h/2); the load slab is then whole cells, whose volume is exact.
// Stated mesh: 5 cells through the depth (50 x 5 x 5, h = 0.01 m).
TEST(Cantilever, ExampleSceneMatchesTimoshenkoAtTheEffectiveLeverArm) {
  const wood::Scene scene = fem_test::example_cantilever();
  const double reference =
      fem_test::timoshenko_distributed_load_deflection(scene, 50.0, 0.01, 0.49, 0.5);
  const TipResult r = solve(scene, 5);
  const double error = r.deflection / reference - 1;
  if (root())
    std::cout << "  example regions 50x5x5 Q2: tip slab mean " << std::setprecision(8)
              << r.deflection << " m, Timoshenko (c = 0.01, load on [0.49, 0.5]) " << reference
              << " m, error " << std::setprecision(4) << 100 * error << " %\n";
  // Same criterion as the end-face cantilever: 1 %, well above the 0.15 % clamp end effect.
  EXPECT_LT(std::abs(error), 0.01);
  // The lever arm matters: the tip formula at the full length 0.5 would be ~9 % off.
  EXPECT_GT(fem_test::timoshenko_tip_deflection(scene, 50.0) / r.deflection - 1, 0.05);
}

// Refinement of the example scene (h = 0.01 -> 0.005 m): with the volumetric selection both
// regions converge to fixed sets of material, so the answer must settle.
TEST(CantileverSweep, ExampleSceneRegionsConverge) {
  const wood::Scene scene = fem_test::example_cantilever();
  const double reference =
      fem_test::timoshenko_distributed_load_deflection(scene, 50.0, 0.01, 0.49, 0.5);
  std::vector<double> d;
  for (const unsigned int n : {5u, 10u}) {
    const TipResult r = solve(scene, n);
    d.push_back(r.deflection);
    if (root())
      std::cout << "  example regions, n_depth " << n << " (" << r.run.dofs << " DoFs): tip "
                << std::setprecision(8) << r.deflection << " m, vs Timoshenko at lever arm 0.485 "
                << std::showpos << std::setprecision(4) << 100 * (r.deflection / reference - 1)
                << std::noshowpos << " %, " << std::setprecision(3) << r.run.wall_time_s << " s\n";
    EXPECT_LT(std::abs(r.deflection / reference - 1), 0.01);
  }
  // The end-face cantilever changes by 0.03 % between 4 and 8 cells through the depth; allow ten
  // times that for the slab regions.
  EXPECT_LT(std::abs(d[1] / d[0] - 1), 0.003);
}
