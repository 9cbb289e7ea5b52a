// Verification of the elastic FE reference against exact and analytic solutions.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <iostream>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/voigt.hpp"
#include "fem_test_scenes.hpp"
#include "fem_test_solve.hpp"

using namespace fem_reference;
using fem_test::box;

namespace {

ProblemSettings settings(unsigned int degree, unsigned int nx, unsigned int ny, unsigned int nz) {
  ProblemSettings s;
  s.degree = degree;
  s.cells = {{nx, ny, nz}};
  s.load_steps = 1;
  return s;
}

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

}  // namespace

// A linear displacement u = A x + b prescribed on the whole boundary of a randomly distorted
// mesh, with the grain oblique to every axis: the FE solution must be the same linear field, to
// solver precision, and the stress the constant C_world : sym(A).
class PatchTest : public ::testing::TestWithParam<unsigned int> {};

TEST_P(PatchTest, DistortedMeshReproducesLinearField) {
  wood::Scene scene = fem_test::box_scene("patch", {0.3, 0.2, 0.1});
  scene.fibers = fem_test::fibers({1, 0.5, 0.3}, {0, 1, 0});
  Eigen::Matrix3d A;
  A << 1.0, 0.3, -0.2, 0.1, -0.5, 0.4, 0.2, 0.25, 0.7;
  A *= 1e-3;
  const Eigen::Vector3d b(1e-4, -2e-4, 3e-4);
  const auto exact = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return A * x + b; };

  ProblemSettings s = settings(GetParam(), 3, 3, 2);
  s.linear.relative_tolerance = 1e-13;
  VerificationHooks hooks;
  hooks.interior_distortion = 0.3;
  hooks.boundary_displacement = exact;
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD, hooks);
  const RunResult r = problem.run();
  EXPECT_EQ(r.newton_iterations, 1u);

  const DisplacementError err = problem.displacement_error(exact);
  EXPECT_LT(err.max_nodal, 1e-10);
  EXPECT_LT(err.l2_relative, 1e-10);

  const FieldStatistics st = problem.field_statistics();
  dealii::SymmetricTensor<2, 3> eps;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = i; j < 3; ++j) eps[i][j] = 0.5 * (A(i, j) + A(j, i));
  const auto C = rotate_to_world(stiffness_from_voigt(scene.material.elastic.stiffness()),
                                 frame_to_tensor(scene.fibers.frame_at(Eigen::Vector3d::Zero())));
  const dealii::SymmetricTensor<2, 3> sigma = C * eps;
  EXPECT_LT((st.mean_stress - sigma).norm() / sigma.norm(), 1e-10);
  EXPECT_LT(st.max_stress_deviation, 1e-9);
  EXPECT_LT(st.max_strain_deviation, 1e-9);
  if (root())
    std::cout << "  patch test Q" << GetParam() << ": nodal error " << err.max_nodal << ", L2 "
              << err.l2_relative << ", stress deviation " << st.max_stress_deviation << '\n';
}

INSTANTIATE_TEST_SUITE_P(Degrees, PatchTest, ::testing::Values(1u, 2u));

namespace {

// A bar 0.2 x 0.02 x 0.02 m loaded by equal and opposite uniform tractions sigma on its end
// faces, held only by a statically determinate 3-2-1 support (A = origin: x, y, z;
// B = (L, 0, 0): y, z; C = (0, W, 0): z). Any uniform strain is compatible with these supports,
// so the exact solution is the homogeneous state and no end effect exists.
struct BarResult {
  FieldStatistics stats;
  RunResult run;
  double sigma;
};

BarResult free_bar(const wood::FiberField& f) {
  const Eigen::Vector3d size(0.2, 0.02, 0.02);
  wood::Scene scene = fem_test::box_scene("bar", size);
  scene.fibers = f;
  const double sigma = 1e6, F = sigma * size[1] * size[2], eps = 1e-9;
  scene.loads.push_back(fem_test::force("left", box({-1, -1, -1}, {eps, 1, 1}), {-F, 0, 0}));
  scene.loads.push_back(
      fem_test::force("right", box({size[0] - eps, -1, -1}, {1, 1, 1}), {F, 0, 0}));
  ProblemSettings s = settings(2, 10, 2, 2);
  // The exact homogeneous state needs tractions on the end faces, not the scenes' body force.
  VerificationHooks hooks;
  hooks.surface_loads = {"left", "right"};
  s.linear.relative_tolerance = 1e-12;
  const Eigen::Vector3d o(0, 0, 0), B(size[0], 0, 0), C(0, size[1], 0);
  hooks.point_constraints = {{o, 0, 0}, {o, 1, 0}, {o, 2, 0}, {B, 1, 0}, {B, 2, 0}, {C, 2, 0}};
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD, hooks);
  BarResult r;
  r.run = problem.run();
  r.stats = problem.field_statistics();
  r.sigma = sigma;
  return r;
}

}  // namespace

TEST(UniaxialBar, AlongTheGrainGivesYoungsModulusAndPoissonContractions) {
  const auto& e = fem_test::spruce().elastic;
  const BarResult r = free_bar(fem_test::fibers({1, 0, 0}, {0, 1, 0}));
  const auto& eps = r.stats.mean_strain;
  EXPECT_NEAR(eps[0][0] / (r.sigma / e.E_L), 1.0, 1e-8);
  EXPECT_NEAR(eps[1][1] / (-e.nu_LR * r.sigma / e.E_L), 1.0, 1e-8);
  EXPECT_NEAR(eps[2][2] / (-e.nu_LT * r.sigma / e.E_L), 1.0, 1e-8);
  EXPECT_LT(std::abs(eps[0][1]) + std::abs(eps[0][2]) + std::abs(eps[1][2]), 1e-8 * eps[0][0]);
  EXPECT_LT(r.stats.max_strain_deviation, 1e-8);
  // The end faces' work-conjugate mean displacements agree with the strain.
  const double stretch = r.run.handle("right").displacement_m.back()[0] -
                         r.run.handle("left").displacement_m.back()[0];
  EXPECT_NEAR(stretch / (0.2 * r.sigma / e.E_L), 1.0, 1e-8);
}

class OffAxisBar : public ::testing::TestWithParam<double> {};

TEST_P(OffAxisBar, ApparentModulusFollowsTheRotatedCompliance) {
  const auto& e = fem_test::spruce().elastic;
  const double t = GetParam() * M_PI / 180, c = std::cos(t), s = std::sin(t);
  // Grain in the x-z plane, which is the L-T plane: L = (c, 0, s), R = y, T = (-s, 0, c).
  const BarResult r = free_bar(fem_test::fibers({c, 0, s}, {0, 1, 0}));
  const double inv_E = std::pow(c, 4) / e.E_L + (1 / e.G_LT - 2 * e.nu_LT / e.E_L) * s * s * c * c +
                       std::pow(s, 4) / e.E_T;
  const double E_apparent = r.sigma / r.stats.mean_strain[0][0];
  EXPECT_NEAR(E_apparent * inv_E, 1.0, 1e-6) << GetParam() << " deg";
  EXPECT_LT(r.stats.max_strain_deviation, 1e-6);
  if (root())
    std::cout << "  theta " << GetParam() << " deg: E_app " << E_apparent << " Pa, formula "
              << 1 / inv_E << " Pa, rel. diff " << E_apparent * inv_E - 1 << '\n';
}

INSTANTIATE_TEST_SUITE_P(Angles, OffAxisBar, ::testing::Values(0.0, 15.0, 30.0, 45.0, 60.0, 90.0));

namespace {

// A prism a x a x L (0.02 x 0.02 x 0.06 m), grain L along z (R = x, T = y), on a base that is a
// roller in z, compressed by u along -z through a displacement load on its top face. The
// minimum against rigid motion: a roller in x at the origin and one in y along the edge y = z = 0
// (the homogeneous state has u_y = 0 there). With only z prescribed at the head, every uniform
// strain is compatible with the supports, so the exact solution is homogeneous uniaxial stress,
// sigma_zz = -E_L u / L, which Q1 and Q2 reproduce to round-off.
constexpr double kPrismA = 0.02, kPrismL = 0.06, kPrismU = 6e-5;  // strain 1e-3

fem_test::Response compressed_prism(unsigned int degree, wood::Components head_components,
                                    const wood::FiberField& grain = fem_test::fibers({0, 0, 1},
                                                                                     {1, 0, 0})) {
  wood::Scene scene = fem_test::box_scene("prism", {kPrismA, kPrismA, kPrismL});
  scene.fibers = grain;
  const double eps = 1e-9;
  const auto roller = [](const std::string& name, wood::Box b, Eigen::Vector3d n) {
    wood::Support s = fem_test::clamp(name, b);
    s.type = wood::Support::Type::roller;
    s.normal = n;
    return s;
  };
  scene.supports.push_back(roller("base", box({-1, -1, -1}, {1, 1, eps}), {0, 0, 1}));
  scene.supports.push_back(roller("pin_x", box({-1, -1, -1}, {eps, eps, eps}), {1, 0, 0}));
  scene.supports.push_back(roller("guide_y", box({-1, -1, -1}, {1, eps, eps}), {0, 1, 0}));
  wood::Load head;
  head.name = "head";
  head.type = wood::Load::Type::displacement;
  head.box = box({-1, -1, kPrismL - eps}, {1, 1, 1});
  // Where the head leaves them free, the lateral entries of value are not used.
  const bool all = head_components == wood::k_all_components;
  head.value = {all ? 0.0 : 1e-5, all ? 0.0 : -2e-5, -kPrismU};
  head.components = head_components;
  scene.loads.push_back(head);
  return fem_test::elastic_response(scene, settings(degree, 2, 2, 6));
}

}  // namespace

// ASTM D143 compression parallel to the grain under a head that drives z and lets the wood
// slide: the reaction is E_L A u / L and the lateral strains are nu_LR u / L, nu_LT u / L (the
// prism widens), to round-off; the head carries no lateral force and its top face moves
// laterally as the strain says. With all three components prescribed the head holds the top
// face's lateral expansion and the reaction is larger.
class LoadingHead : public ::testing::TestWithParam<unsigned int> {};

TEST_P(LoadingHead, PrescribingOnlyZGivesHomogeneousUniaxialStress) {
  const auto& e = fem_test::spruce().elastic;
  const fem_test::Response r = compressed_prism(GetParam(), {{false, false, true}});
  const double strain = kPrismU / kPrismL, A = kPrismA * kPrismA;
  const Eigen::Vector3d R = r.run.handle("head").reaction_force_N.back();
  EXPECT_NEAR(R.z() / (-e.E_L * A * strain), 1.0, 1e-8);
  // The free components carry no reaction: nothing is summed over them.
  EXPECT_EQ(R.x(), 0.0);
  EXPECT_EQ(R.y(), 0.0);
  const auto& eps = r.stats.mean_strain;
  EXPECT_NEAR(eps[2][2] / -strain, 1.0, 1e-8);
  EXPECT_NEAR(eps[0][0] / (e.nu_LR * strain), 1.0, 1e-8);
  EXPECT_NEAR(eps[1][1] / (e.nu_LT * strain), 1.0, 1e-8);
  EXPECT_LT(std::abs(eps[0][1]) + std::abs(eps[0][2]) + std::abs(eps[1][2]), 1e-8 * strain);
  EXPECT_LT(r.stats.max_strain_deviation, 1e-8);
  // The head's displacement: the imposed -u in z; in x and y the mean over its face of the
  // solution, eps_xx x and eps_yy y with mean x = mean y = a / 2 (symmetric node sets).
  const Eigen::Vector3d u = r.run.handle("head").displacement_m.back();
  EXPECT_NEAR(u.z() / -kPrismU, 1.0, 1e-12);
  EXPECT_NEAR(u.x() / (0.5 * kPrismA * e.nu_LR * strain), 1.0, 1e-8);
  EXPECT_NEAR(u.y() / (0.5 * kPrismA * e.nu_LT * strain), 1.0, 1e-8);
  // The base carries the load; the rigid-motion supports nothing.
  EXPECT_NEAR(r.run.handle("base").reaction_force_N.back().z() / -R.z(), 1.0, 1e-8);
  EXPECT_LT(std::abs(r.run.handle("pin_x").reaction_force_N.back().x()), 1e-8 * std::abs(R.z()));
  EXPECT_LT(std::abs(r.run.handle("guide_y").reaction_force_N.back().y()), 1e-8 * std::abs(R.z()));

  // All three prescribed: the top face is held laterally, the state is no longer homogeneous
  // and the prism is stiffer.
  const fem_test::Response clamped = compressed_prism(GetParam(), wood::k_all_components);
  const Eigen::Vector3d Rc = clamped.run.handle("head").reaction_force_N.back();
  if (root())
    std::cout << "[ figure ] loading head Q" << GetParam() << ": R_z = " << R.z()
              << " N (E_L A u / L = " << -e.E_L * A * strain << " N); all components prescribed "
              << Rc.z() << " N, ratio " << Rc.z() / R.z() << ", strain deviation "
              << clamped.stats.max_strain_deviation << '\n';
  // Along the grain the lateral strain is small (nu u / L) and only the top face is held, so
  // the excess is small: measured 1.0030 (Q1) and 1.0024 (Q2) on 2 x 2 x 6 cells.
  EXPECT_GT(Rc.z() / R.z(), 1.001);
  EXPECT_GT(clamped.stats.max_strain_deviation, 1e-3);
}

// Grain at 30 degrees to z in the x-z plane (the L-T plane; R = y): uniaxial stress along z is
// still the exact state under the free head, now with the shear strain of the oblique grain, so
// the head slides along x with the top face: u_x = eps_xx x + 2 eps_xz z (the base stays flat).
// The reaction follows the rotated compliance, 1 / E_z = c^4 / E_L + (1 / G_LT - 2 nu_LT / E_L)
// s^2 c^2 + s^4 / E_T (as OffAxisBar). Held in x and y, the head pushes sideways.
TEST_P(LoadingHead, OffAxisGrainShearsAndTheFreeHeadSlides) {
  const auto& e = fem_test::spruce().elastic;
  const double t = M_PI / 6, c = std::cos(t), s = std::sin(t);
  const wood::FiberField grain = fem_test::fibers({s, 0, c}, {0, 1, 0});
  const fem_test::Response r = compressed_prism(GetParam(), {{false, false, true}}, grain);
  const double strain = kPrismU / kPrismL, A = kPrismA * kPrismA;
  const double inv_E = std::pow(c, 4) / e.E_L + (1 / e.G_LT - 2 * e.nu_LT / e.E_L) * s * s * c * c +
                       std::pow(s, 4) / e.E_T;
  const Eigen::Vector3d R = r.run.handle("head").reaction_force_N.back();
  EXPECT_NEAR(R.z() * inv_E / (-A * strain), 1.0, 1e-8);
  EXPECT_EQ(R.x(), 0.0);
  EXPECT_EQ(R.y(), 0.0);
  EXPECT_LT(r.stats.max_strain_deviation, 1e-8);
  const auto& eps = r.stats.mean_strain;
  const double slide = 0.5 * kPrismA * eps[0][0] + 2 * eps[0][2] * kPrismL;
  const Eigen::Vector3d u = r.run.handle("head").displacement_m.back();
  EXPECT_NEAR(u.x() / slide, 1.0, 1e-8);
  EXPECT_GT(std::abs(u.x()), 0.5 * kPrismU);  // it slides about as far as it moves down
  const fem_test::Response held = compressed_prism(GetParam(), wood::k_all_components, grain);
  const Eigen::Vector3d Rh = held.run.handle("head").reaction_force_N.back();
  if (root())
    std::cout << "[ figure ] loading head, grain at 30 deg, Q" << GetParam() << ": R_z = " << R.z()
              << " N, head u_x / u_z = " << u.x() / -kPrismU
              << ", 2 eps_xz / eps_zz = " << 2 * eps[0][2] / eps[2][2] << "; held: R = ("
              << Rh.transpose() << ") N\n";
  // Held, the head restrains the shear: a lateral force and a stiffer prism (measured
  // |R_x| / |R_z| = 0.12 (Q1), 0.068 (Q2) and R_z ratios 1.23, 1.12 on 2 x 2 x 6 cells; the held
  // corners are singular, so these are mesh dependent).
  EXPECT_GT(std::abs(Rh.x()), 0.03 * std::abs(Rh.z()));
  EXPECT_GT(Rh.z() / R.z(), 1.05);
}

INSTANTIATE_TEST_SUITE_P(Degrees, LoadingHead, ::testing::Values(1u, 2u));

// The example scene's regions with the shared semantics (body force in the tip slab, clamp slab):
// the root's reaction is the force it exerts on the body, +50 N up against the -50 N load.
TEST(Cantilever, ReactionBalancesTheTipLoad) {
  const wood::Scene scene = fem_test::example_cantilever();
  OrthotropicProblem<3> problem(scene, settings(2, 20, 2, 2), MPI_COMM_WORLD);
  const RunResult r = problem.run();
  const Eigen::Vector3d R = r.handle("root").reaction_force_N.back();
  EXPECT_NEAR(R[2], 50.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.handle("tip").reaction_force_N.back()[2], -50.0);
  EXPECT_NEAR(R[0], 0.0, 1e-6);
  EXPECT_NEAR(R[1], 0.0, 1e-6);
  EXPECT_EQ(r.newton_iterations, 1u);
}
